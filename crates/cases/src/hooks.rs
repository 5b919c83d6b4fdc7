//! Named points between the steps of a change where a test can step in (swap a file, remove a
//! case, truncate a file being hashed), so that races are tested deterministically rather than
//! by luck. A hook belongs to the thread that set it; no other thread sees it.

use std::cell::RefCell;

type Hook = Box<dyn FnMut(&str)>;

thread_local! {
    static HOOK: RefCell<Option<Hook>> = const { RefCell::new(None) };
}

/// Calls `f` with the point's name at every hook point this thread passes, until [`clear`].
pub fn set(f: impl FnMut(&str) + 'static) {
    HOOK.with(|h| *h.borrow_mut() = Some(Box::new(f)));
}

pub fn clear() {
    HOOK.with(|h| *h.borrow_mut() = None);
}

/// A hook point. Points: `hashed-block` (a block of a file was read and hashed), `staged` (a
/// new case's files are copied in, its transaction not begun), `import-checked` (an import's
/// paths were checked, its files not yet read), `removed` (a case's rows are gone, its unused
/// files not yet).
pub(crate) fn at(point: &str) {
    HOOK.with(|h| {
        // Taken out while it runs, so a hook that calls back into the library does not recurse.
        let taken = h.borrow_mut().take();
        if let Some(mut f) = taken {
            f(point);
            let mut slot = h.borrow_mut();
            if slot.is_none() {
                *slot = Some(f);
            }
        }
    });
}
