//! The SQLite case library: one database file (`cases.sqlite`) and the file store beside it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use rusqlite::{Connection, OptionalExtension, Transaction, TransactionBehavior, params};

use crate::schema::{SCHEMA_VERSION, migrate, version};
use crate::space::Space;
use crate::{
    Annotations, Case, CaseError, CaseFile, CaseId, CaseStore, CaseSummary, CheckReport, Landmark, Measurement,
    MeasurementKind, NewCase, NewFile, Note, SavedView, Storage, files, hooks,
};

/// Where the library lives unless `--library DIR` or `VENA_LIBRARY` says otherwise: the
/// platform's data directory.
pub fn default_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("VENA_LIBRARY").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(dir));
    }
    directories::ProjectDirs::from("org", "Vena", "Vena").map(|d| d.data_dir().join("library"))
}

pub struct Library {
    conn: Connection,
    dir: PathBuf,
}

impl Library {
    /// Opens (or makes) the library in `dir`, bringing an older database up to date.
    pub fn open(dir: &Path) -> Result<Library, CaseError> {
        refuse_url(dir)?;
        std::fs::create_dir_all(dir).map_err(CaseError::io(dir))?;
        let path = dir.join("cases.sqlite");
        refuse_lost_database(dir, &path)?;
        let db = |source| CaseError::Database { path: path.clone(), source };
        let mut conn = open_plain(&path).map_err(db)?;
        // Another process may hold the write lock for a moment: wait rather than fail.
        conn.busy_timeout(Duration::from_secs(30)).map_err(db)?;
        // What the file is, before anything in it is changed (the journal mode is a change).
        let found = version(&conn).map_err(db)?;
        if found > SCHEMA_VERSION {
            return Err(CaseError::Newer { path, found, known: SCHEMA_VERSION });
        }
        if found < 0 {
            return Err(CaseError::Invalid(format!(
                "{}: not a case library (its schema version is {found})",
                path.display()
            )));
        }
        if found == 0 && has_tables(&conn).map_err(db)? {
            return Err(CaseError::Invalid(format!(
                "{}: another program's database (it has tables but no case library version); \
                 give the case library a directory of its own",
                path.display()
            )));
        }
        conn.pragma_update(None, "journal_mode", "WAL").map_err(db)?;
        conn.pragma_update(None, "synchronous", "FULL").map_err(db)?;
        conn.pragma_update(None, "foreign_keys", true).map_err(db)?;
        if found < SCHEMA_VERSION {
            let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate).map_err(db)?;
            migrate(&tx, SCHEMA_VERSION).map_err(db)?;
            tx.commit().map_err(db)?;
        }
        Ok(Library { conn, dir: dir.to_owned() })
    }

    /// Opens a library whose schema stops at `version` (for testing migrations).
    #[doc(hidden)]
    pub fn open_at_version(dir: &Path, target: i64) -> Result<Library, CaseError> {
        std::fs::create_dir_all(dir).map_err(CaseError::io(dir))?;
        let path = dir.join("cases.sqlite");
        let db = |source| CaseError::Database { path: path.clone(), source };
        let mut conn = open_plain(&path).map_err(db)?;
        conn.pragma_update(None, "foreign_keys", true).map_err(db)?;
        let tx = conn.transaction().map_err(db)?;
        migrate(&tx, target).map_err(db)?;
        tx.commit().map_err(db)?;
        Ok(Library { conn, dir: dir.to_owned() })
    }

    /// Runs raw SQL (for testing migrations with data of an older version).
    #[doc(hidden)]
    pub fn execute_batch(&self, sql: &str) -> Result<(), CaseError> {
        self.conn.execute_batch(sql).map_err(|e| self.db(e))
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn db(&self, source: rusqlite::Error) -> CaseError {
        CaseError::Database { path: self.dir.join("cases.sqlite"), source }
    }

    /// One change: an immediate transaction, committed only when `f` succeeds.
    fn change<T>(&mut self, f: impl FnOnce(&Transaction, &Path) -> Result<T, CaseError>) -> Result<T, CaseError> {
        let path = self.dir.join("cases.sqlite");
        let db = |source| CaseError::Database { path: path.clone(), source };
        let tx = self.conn.transaction_with_behavior(TransactionBehavior::Immediate).map_err(db)?;
        let out = f(&tx, &self.dir)?;
        tx.commit().map_err(db)?;
        Ok(out)
    }
}

/// A library is a directory. A value like `postgresql://…` or `file:…` is an address, which
/// SQLite would take as a URI (`file:mem?mode=memory` keeps nothing) or which would become a
/// local folder named `postgresql:`.
fn refuse_url(dir: &Path) -> Result<(), CaseError> {
    let text = dir.to_string_lossy();
    let scheme = text
        .split_once(':')
        .map(|(s, _)| s)
        .filter(|s| s.len() > 1 && s.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)));
    match scheme {
        Some(s) => Err(CaseError::Invalid(format!(
            "'{text}' is an address ({s}:), not a directory: the case library is a directory on this \
             machine (a department's PostgreSQL library is not served yet)"
        ))),
        None => Ok(()),
    }
}

/// A database that is missing or empty beside stored model files was lost (truncated, deleted):
/// opening it as a new library would call it sound with 0 cases and orphan every model.
fn refuse_lost_database(dir: &Path, path: &Path) -> Result<(), CaseError> {
    let empty = |p: &Path| std::fs::metadata(p).map_or(true, |m| m.len() == 0);
    if !empty(path) || !empty(&dir.join("cases.sqlite-wal")) {
        return Ok(());
    }
    let stored = files::stored_hashes(dir).len();
    if stored == 0 {
        return Ok(());
    }
    Err(CaseError::Invalid(format!(
        "{}: the database is missing or empty, but the library holds {stored} stored model file(s): \
         it was lost or truncated. Restore cases.sqlite from a backup; Vena will not start an empty \
         library over the orphaned models",
        path.display()
    )))
}

/// Opens the database file as a plain path, never as an SQLite URI.
fn open_plain(path: &Path) -> rusqlite::Result<Connection> {
    use rusqlite::OpenFlags;
    Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_WRITE | OpenFlags::SQLITE_OPEN_CREATE | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
}

/// Whether the database holds any table (vena's or another program's).
fn has_tables(conn: &Connection) -> rusqlite::Result<bool> {
    conn.query_row("SELECT count(*) FROM sqlite_master WHERE type = 'table'", [], |r| r.get::<_, i64>(0)).map(|n| n > 0)
}

fn sql(dir: &Path) -> impl Fn(rusqlite::Error) -> CaseError + '_ {
    move |source| CaseError::Database { path: dir.join("cases.sqlite"), source }
}

fn check_exists(tx: &Transaction, dir: &Path, id: CaseId) -> Result<(), CaseError> {
    let found: Option<i64> =
        tx.query_row("SELECT id FROM cases WHERE id = ?1", [id], |r| r.get(0)).optional().map_err(sql(dir))?;
    found.map(|_| ()).ok_or(CaseError::NoCase(id))
}

fn touch(tx: &Transaction, dir: &Path, id: CaseId) -> Result<(), CaseError> {
    tx.execute("UPDATE cases SET modified = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1", [id])
        .map_err(sql(dir))?;
    reindex(tx, id).map_err(sql(dir))
}

/// Puts a case's searchable text into the full-text index again.
pub(crate) fn reindex(tx: &Transaction, id: CaseId) -> rusqlite::Result<()> {
    let text: String = tx.query_row(
        "SELECT concat_ws(' ',
            (SELECT name FROM cases WHERE id = ?1),
            (SELECT group_concat(key || ' ' || value, ' ') FROM fields WHERE case_id = ?1),
            (SELECT group_concat(text, ' ') FROM notes WHERE case_id = ?1),
            (SELECT group_concat(name, ' ') FROM files WHERE case_id = ?1),
            (SELECT group_concat(label || ' ' || comment, ' ') FROM landmarks WHERE case_id = ?1),
            (SELECT group_concat(label || ' ' || comment, ' ') FROM measurements WHERE case_id = ?1))",
        [id],
        |r| r.get(0),
    )?;
    tx.execute("DELETE FROM case_text WHERE rowid = ?1", [id])?;
    tx.execute("INSERT INTO case_text (rowid, text) VALUES (?1, ?2)", params![id, text])?;
    Ok(())
}

/// A user's words as an FTS5 query: each a quoted prefix, all of them required. A word is a run
/// of letters and digits, as the index splits text; punctuation (`_`, `-`, `.`) only separates
/// words, so a search of punctuation alone has no words and lists every case.
fn fts_query(search: &str) -> Option<String> {
    let words: Vec<String> = search
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| format!("\"{}\"*", w.replace('"', "\"\"")))
        .collect();
    (!words.is_empty()).then(|| words.join(" "))
}

/// A new file made ready outside any transaction: copied in (not yet installed) and hashed, or
/// hashed where it lies.
struct Prepared {
    name: String,
    space: Space,
    hash: String,
    size: u64,
    storage: Storage,
    staged: Option<files::Staged>,
}

/// Copies (or, linked, hashes) a new file. The slow part of adding a file, done before the
/// transaction so that no other writer waits for it.
fn prepare(dir: &Path, file: &NewFile) -> Result<Prepared, CaseError> {
    let path = &file.path;
    let name = file.name.clone().unwrap_or_else(|| {
        path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| path.display().to_string())
    });
    let untrusted = file.expect.is_some();
    let (hash, size, storage, staged) = if file.link {
        let absolute = std::path::absolute(path).map_err(CaseError::io(path))?;
        if absolute.to_str().is_none() {
            return Err(CaseError::Invalid(format!(
                "{}: the path is not valid UTF-8, so it cannot be kept as a link; copy the file in instead",
                absolute.display()
            )));
        }
        let (hash, size) = files::hash_file(path)?;
        (hash, size, Storage::Linked(absolute), None)
    } else {
        let staged = files::stage(dir, path, !untrusted)?;
        (staged.hash.clone(), staged.size, Storage::Copied, Some(staged))
    };
    if let Some((want, want_size)) = &file.expect
        && (&hash != want || size != *want_size)
    {
        return Err(CaseError::Import {
            path: path.clone(),
            reason: format!(
                "its contents do not match case.json ({size} bytes with hash {hash}; case.json says {want_size} bytes, {want})"
            ),
        });
    }
    let space = match (file.space, &staged) {
        (Some(s), _) => s,
        // Read from the copy: the bytes that were hashed.
        (None, Some(staged)) => Space::of_file(staged.path()),
        (None, None) => Space::of_file(path),
    };
    Ok(Prepared { name, space, hash, size, storage, staged })
}

/// Installs a prepared file as file `position` of case `id`, inside the change's transaction.
fn insert_file(tx: &Transaction, dir: &Path, id: CaseId, position: u32, file: Prepared) -> Result<CaseFile, CaseError> {
    let Prepared { name, space, hash, size, storage, staged } = file;
    if let Some(staged) = staged {
        staged.install(dir)?;
    }
    let linked = match &storage {
        Storage::Linked(p) => Some(p.to_string_lossy().into_owned()),
        Storage::Copied => None,
    };
    tx.execute(
        "INSERT INTO files (case_id, position, name, hash, size, linked_path, space) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
        params![id, position, name, hash, size as i64, linked, space.name()],
    )
    .map_err(sql(dir))?;
    Ok(CaseFile { name, hash, size, storage, space })
}

fn insert_landmark(tx: &Transaction, dir: &Path, id: CaseId, l: &Landmark) -> Result<(), CaseError> {
    if !l.position.iter().all(|v| v.is_finite()) {
        return Err(CaseError::Invalid(format!("landmark '{}': its position is not a finite point", l.label)));
    }
    tx.execute(
        "INSERT INTO landmarks (case_id, file, label, comment, x, y, z) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
        params![id, l.file, l.label, l.comment, l.position[0], l.position[1], l.position[2]],
    )
    .map_err(sql(dir))?;
    Ok(())
}

fn insert_annotations(tx: &Transaction, dir: &Path, id: CaseId, a: &Annotations) -> Result<(), CaseError> {
    for l in &a.landmarks {
        insert_landmark(tx, dir, id, l)?;
    }
    for m in &a.measurements {
        // Refused at the door: a NaN or infinite value would be exported as null and never import.
        if !m.value.is_finite() || !m.points.iter().flatten().all(|v| v.is_finite()) {
            return Err(CaseError::Invalid(format!("measurement '{}': its value or points are not finite", m.label)));
        }
        let points = serde_json::to_string(&m.points).map_err(|e| CaseError::Invalid(e.to_string()))?;
        tx.execute(
            "INSERT INTO measurements (case_id, file, kind, label, comment, points, value, unit) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
            params![id, m.file, m.kind.name(), m.label, m.comment, points, m.value, m.unit],
        )
        .map_err(sql(dir))?;
    }
    for v in &a.views {
        let state = serde_json::to_string(&v.state).map_err(|e| CaseError::Invalid(e.to_string()))?;
        tx.execute(
            "INSERT INTO views (case_id, name, state, thumbnail) VALUES (?1, ?2, ?3, ?4)",
            params![id, v.name, state, v.thumbnail],
        )
        .map_err(sql(dir))?;
    }
    if a.thumbnail.is_some() {
        tx.execute("UPDATE cases SET thumbnail = ?2 WHERE id = ?1", params![id, a.thumbnail]).map_err(sql(dir))?;
    }
    Ok(())
}

impl CaseStore for Library {
    fn add_case(&mut self, new: &NewCase) -> Result<CaseId, CaseError> {
        if new.name.trim().is_empty() {
            return Err(CaseError::Invalid("a case needs a name".to_owned()));
        }
        for f in &new.files {
            if !f.path.is_file() {
                let what = if f.path.exists() { "not a regular file" } else { "no such file" };
                return Err(CaseError::Invalid(format!("{}: {what}", f.path.display())));
            }
        }
        let prepared = new.files.iter().map(|f| prepare(&self.dir, f)).collect::<Result<Vec<_>, _>>()?;
        hooks::at("staged");
        self.change(|tx, dir| {
            let created = new.created.as_deref().filter(|t| crate::is_timestamp(t));
            tx.execute(
                "INSERT INTO cases (id, name, created) VALUES ((SELECT last + 1 FROM case_ids), ?1, \
                 coalesce(?2, strftime('%Y-%m-%dT%H:%M:%fZ', 'now')))",
                params![&new.name, created],
            )
            .map_err(sql(dir))?;
            let id = tx.last_insert_rowid();
            for (k, v) in &new.fields {
                tx.execute("INSERT INTO fields (case_id, key, value) VALUES (?1, ?2, ?3)", params![id, k, v])
                    .map_err(sql(dir))?;
            }
            for n in &new.notes {
                let created = n.created.as_deref().filter(|t| crate::is_timestamp(t));
                tx.execute(
                    "INSERT INTO notes (case_id, text, created) VALUES (?1, ?2, \
                     coalesce(?3, strftime('%Y-%m-%dT%H:%M:%fZ', 'now')))",
                    params![id, n.text, created],
                )
                .map_err(sql(dir))?;
            }
            for (k, file) in prepared.into_iter().enumerate() {
                insert_file(tx, dir, id, k as u32, file)?;
            }
            insert_annotations(tx, dir, id, &new.annotations)?;
            reindex(tx, id).map_err(sql(dir))?;
            Ok(id)
        })
    }

    fn list(&self, search: Option<&str>) -> Result<Vec<CaseSummary>, CaseError> {
        let query = search.and_then(fts_query);
        let base = "SELECT c.id, c.name, c.modified,
                (SELECT json_group_object(key, value) FROM fields WHERE case_id = c.id),
                (SELECT json_group_array(name) FROM (SELECT name FROM files WHERE case_id = c.id ORDER BY position)),
                (SELECT count(*) FROM notes WHERE case_id = c.id),
                (SELECT count(*) FROM landmarks WHERE case_id = c.id)
             FROM cases c";
        let sql_text = match query {
            Some(_) => format!(
                "{base} WHERE c.id IN (SELECT rowid FROM case_text WHERE case_text MATCH ?1) ORDER BY c.modified DESC, c.id DESC"
            ),
            None => format!("{base} ORDER BY c.modified DESC, c.id DESC"),
        };
        let mut stmt = self.conn.prepare(&sql_text).map_err(|e| self.db(e))?;
        let row = |r: &rusqlite::Row| -> rusqlite::Result<CaseSummary> {
            let fields: String = r.get(3)?;
            let files: String = r.get(4)?;
            Ok(CaseSummary {
                id: r.get(0)?,
                name: r.get(1)?,
                modified: r.get(2)?,
                fields: serde_json::from_str(&fields).unwrap_or_default(),
                files: serde_json::from_str(&files).unwrap_or_default(),
                notes: r.get(5)?,
                landmarks: r.get(6)?,
            })
        };
        let rows = match &query {
            Some(q) => stmt.query_map([q], row),
            None => stmt.query_map([], row),
        }
        .map_err(|e| self.db(e))?;
        rows.collect::<Result<_, _>>().map_err(|e| self.db(e))
    }

    fn case(&self, id: CaseId) -> Result<Case, CaseError> {
        let db = |e| self.db(e);
        let (name, created, modified, thumbnail): (String, String, String, Option<Vec<u8>>) = self
            .conn
            .query_row("SELECT name, created, modified, thumbnail FROM cases WHERE id = ?1", [id], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?))
            })
            .optional()
            .map_err(db)?
            .ok_or(CaseError::NoCase(id))?;
        let fields: BTreeMap<String, String> = self
            .conn
            .prepare("SELECT key, value FROM fields WHERE case_id = ?1 ORDER BY key")
            .and_then(|mut s| s.query_map([id], |r| Ok((r.get(0)?, r.get(1)?)))?.collect())
            .map_err(db)?;
        let notes: Vec<Note> = self
            .conn
            .prepare("SELECT created, text FROM notes WHERE case_id = ?1 ORDER BY id")
            .and_then(|mut s| s.query_map([id], |r| Ok(Note { created: r.get(0)?, text: r.get(1)? }))?.collect())
            .map_err(db)?;
        let files: Vec<CaseFile> = self
            .conn
            .prepare("SELECT name, hash, size, linked_path, space FROM files WHERE case_id = ?1 ORDER BY position")
            .and_then(|mut s| {
                s.query_map([id], |r| {
                    let linked: Option<String> = r.get(3)?;
                    let space: String = r.get(4)?;
                    Ok(CaseFile {
                        name: r.get(0)?,
                        hash: r.get(1)?,
                        size: r.get::<_, i64>(2)? as u64,
                        storage: linked.map_or(Storage::Copied, |p| Storage::Linked(PathBuf::from(p))),
                        space: Space::parse(&space).unwrap_or_default(),
                    })
                })?
                .collect()
            })
            .map_err(db)?;
        let landmarks: Vec<Landmark> = self
            .conn
            .prepare("SELECT label, comment, x, y, z, file FROM landmarks WHERE case_id = ?1 ORDER BY id")
            .and_then(|mut s| {
                s.query_map([id], |r| {
                    Ok(Landmark {
                        label: r.get(0)?,
                        comment: r.get(1)?,
                        position: [r.get(2)?, r.get(3)?, r.get(4)?],
                        file: r.get(5)?,
                    })
                })?
                .collect()
            })
            .map_err(db)?;
        let measurements: Vec<Measurement> = self
            .conn
            .prepare("SELECT kind, label, comment, points, value, unit, file FROM measurements WHERE case_id = ?1 ORDER BY id")
            .and_then(|mut s| {
                s.query_map([id], |r| {
                    let kind: String = r.get(0)?;
                    let points: String = r.get(3)?;
                    Ok(Measurement {
                        kind: MeasurementKind::parse(&kind).unwrap_or(MeasurementKind::Distance),
                        label: r.get(1)?,
                        comment: r.get(2)?,
                        points: serde_json::from_str(&points).unwrap_or_default(),
                        value: r.get(4)?,
                        unit: r.get(5)?,
                        file: r.get(6)?,
                    })
                })?
                .collect()
            })
            .map_err(db)?;
        let views: Vec<SavedView> = self
            .conn
            .prepare("SELECT name, state, thumbnail FROM views WHERE case_id = ?1 ORDER BY id")
            .and_then(|mut s| {
                s.query_map([id], |r| {
                    let state: String = r.get(1)?;
                    Ok(SavedView {
                        name: r.get(0)?,
                        state: serde_json::from_str(&state).unwrap_or(serde_json::Value::Null),
                        thumbnail: r.get(2)?,
                    })
                })?
                .collect()
            })
            .map_err(db)?;
        Ok(Case { id, name, created, modified, fields, notes, files, landmarks, measurements, views, thumbnail })
    }

    fn thumbnail(&self, id: CaseId) -> Result<Option<Vec<u8>>, CaseError> {
        self.conn
            .query_row("SELECT thumbnail FROM cases WHERE id = ?1", [id], |r| r.get(0))
            .optional()
            .map_err(|e| self.db(e))?
            .ok_or(CaseError::NoCase(id))
    }

    fn add_note(&mut self, id: CaseId, text: &str) -> Result<(), CaseError> {
        if text.trim().is_empty() {
            return Err(CaseError::Invalid("the note is empty".to_owned()));
        }
        self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            tx.execute("INSERT INTO notes (case_id, text) VALUES (?1, ?2)", params![id, text]).map_err(sql(dir))?;
            touch(tx, dir, id)
        })
    }

    fn add_landmark(&mut self, id: CaseId, landmark: &Landmark) -> Result<(), CaseError> {
        self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            insert_landmark(tx, dir, id, landmark)?;
            touch(tx, dir, id)
        })
    }

    fn set_fields(
        &mut self,
        id: CaseId,
        name: Option<&str>,
        fields: &BTreeMap<String, String>,
    ) -> Result<(), CaseError> {
        self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            if let Some(n) = name.filter(|n| !n.trim().is_empty()) {
                tx.execute("UPDATE cases SET name = ?2 WHERE id = ?1", params![id, n]).map_err(sql(dir))?;
            }
            for (k, v) in fields {
                if v.is_empty() {
                    tx.execute("DELETE FROM fields WHERE case_id = ?1 AND key = ?2", params![id, k])
                        .map_err(sql(dir))?;
                } else {
                    tx.execute(
                        "INSERT OR REPLACE INTO fields (case_id, key, value) VALUES (?1, ?2, ?3)",
                        params![id, k, v],
                    )
                    .map_err(sql(dir))?;
                }
            }
            touch(tx, dir, id)
        })
    }

    fn add_file(&mut self, id: CaseId, path: &Path, link: bool) -> Result<CaseFile, CaseError> {
        let prepared = prepare(&self.dir, &NewFile { path: path.to_owned(), link, ..Default::default() })?;
        self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            let next: u32 = tx
                .query_row("SELECT coalesce(max(position) + 1, 0) FROM files WHERE case_id = ?1", [id], |r| r.get(0))
                .map_err(sql(dir))?;
            let file = insert_file(tx, dir, id, next, prepared)?;
            touch(tx, dir, id)?;
            Ok(file)
        })
    }

    fn save_annotations(&mut self, id: CaseId, a: &Annotations) -> Result<(), CaseError> {
        self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            for table in ["landmarks", "measurements", "views"] {
                tx.execute(&format!("DELETE FROM {table} WHERE case_id = ?1"), [id]).map_err(sql(dir))?;
            }
            insert_annotations(tx, dir, id, a)?;
            touch(tx, dir, id)
        })
    }

    fn add_annotations(&mut self, id: CaseId, a: &Annotations) -> Result<(), CaseError> {
        self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            insert_annotations(tx, dir, id, a)?;
            touch(tx, dir, id)
        })
    }

    fn remove(&mut self, id: CaseId) -> Result<(), CaseError> {
        let hashes: Vec<String> = self.change(|tx, dir| {
            check_exists(tx, dir, id)?;
            let hashes: Vec<String> = tx
                .prepare("SELECT hash FROM files WHERE case_id = ?1 AND linked_path IS NULL")
                .and_then(|mut s| s.query_map([id], |r| r.get(0))?.collect())
                .map_err(sql(dir))?;
            tx.execute("DELETE FROM cases WHERE id = ?1", [id]).map_err(sql(dir))?;
            tx.execute("DELETE FROM case_text WHERE rowid = ?1", [id]).map_err(sql(dir))?;
            Ok(hashes)
        })?;
        hooks::at("removed");
        // A stored file no case names now goes too, counted and deleted under the write lock so
        // that no add can name it in between (an add installs its own copy under the same lock).
        // A crash before this leaves an unused file, which `check` reports and `clean` removes,
        // never a case without its file.
        self.change(|tx, dir| {
            for h in hashes {
                if unused(tx, &h).map_err(sql(dir))? {
                    let _ = std::fs::remove_file(files::path_of(dir, &h));
                }
            }
            Ok(())
        })
    }

    fn open_file(&self, file: &CaseFile) -> Result<PathBuf, CaseError> {
        let path = self.locate(file)?;
        let (found, _) = files::hash_file(&path)?;
        if found == file.hash {
            return Ok(path);
        }
        let (name, expected) = (file.name.clone(), file.hash.clone());
        Err(match &file.storage {
            Storage::Copied => CaseError::Damaged { name, path, expected, found },
            Storage::Linked(_) => CaseError::Changed { name, path, expected, found },
        })
    }

    fn locate(&self, file: &CaseFile) -> Result<PathBuf, CaseError> {
        match &file.storage {
            Storage::Copied => Ok(files::path_of(&self.dir, &file.hash)),
            Storage::Linked(p) if !p.exists() => Err(CaseError::Missing { name: file.name.clone(), path: p.clone() }),
            Storage::Linked(p) => Ok(p.clone()),
        }
    }

    fn check(&self) -> Result<CheckReport, CaseError> {
        let db = |e| self.db(e);
        let mut report = CheckReport::default();
        let integrity: Vec<String> = self
            .conn
            .prepare("PRAGMA integrity_check")
            .and_then(|mut s| s.query_map([], |r| r.get(0))?.collect())
            .map_err(db)?;
        if integrity != ["ok"] {
            report.problems.extend(integrity.into_iter().map(|l| format!("database: {l}")));
        }
        let keys: Vec<String> = self
            .conn
            .prepare("PRAGMA foreign_key_check")
            .and_then(|mut s| s.query_map([], |r| r.get(0))?.collect())
            .map_err(db)?;
        report.problems.extend(keys.into_iter().map(|t| format!("database: a row of {t} belongs to no case")));
        report.cases =
            self.conn.query_row("SELECT count(*) FROM cases", [], |r| r.get::<_, i64>(0)).map_err(db)? as u64;
        let stored: Vec<(i64, String, String, Option<String>)> = self
            .conn
            .prepare("SELECT case_id, name, hash, linked_path FROM files ORDER BY case_id, position")
            .and_then(|mut s| s.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))?.collect())
            .map_err(db)?;
        // Each stored file is hashed once; its verdict is told to every case that uses it.
        let mut verdicts: std::collections::HashMap<String, Option<String>> = std::collections::HashMap::new();
        for (case, name, hash, linked) in stored {
            match linked {
                None => {
                    let verdict = verdicts.entry(hash.clone()).or_insert_with(|| {
                        report.files_checked += 1;
                        files::verify(&self.dir, &name, &hash).err().map(|e| e.to_string())
                    });
                    if let Some(e) = verdict {
                        report.problems.push(format!("case {case}: {e}"));
                    }
                }
                Some(p) => {
                    report.files_checked += 1;
                    match files::hash_file(Path::new(&p)) {
                        Ok((h, _)) if h == hash => {}
                        Ok(_) => report
                            .problems
                            .push(format!("case {case}: the linked file {p} has changed since it was added")),
                        Err(_) if !Path::new(&p).exists() => {
                            report.problems.push(format!("case {case}: the linked file {p} is missing or moved"))
                        }
                        Err(e) => report.problems.push(format!("case {case}: the linked file cannot be read: {e}")),
                    }
                }
            }
        }
        for h in files::stored_hashes(&self.dir) {
            if !verdicts.contains_key(&h) {
                let path = files::path_of(&self.dir, &h);
                let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
                report.problems.push(format!(
                    "{}: a stored file ({size} bytes) that no case uses (`vena case check --clean` removes it)",
                    path.display()
                ));
            }
        }
        for (path, size, orphan) in files::partial_copies(&self.dir) {
            if orphan {
                report.problems.push(format!(
                    "{}: a partial copy ({size} bytes) left by an add that was interrupted \
                     (`vena case check --clean` removes it)",
                    path.display()
                ));
            }
        }
        Ok(report)
    }

    fn clean(&mut self) -> Result<Vec<String>, CaseError> {
        self.change(|tx, dir| {
            let mut removed = Vec::new();
            for h in files::stored_hashes(dir) {
                if unused(tx, &h).map_err(sql(dir))? {
                    let path = files::path_of(dir, &h);
                    std::fs::remove_file(&path).map_err(CaseError::io(&path))?;
                    removed.push(format!("removed {}, which no case used", path.display()));
                }
            }
            for (path, size, orphan) in files::partial_copies(dir) {
                if orphan {
                    std::fs::remove_file(&path).map_err(CaseError::io(&path))?;
                    removed.push(format!("removed {} ({size} bytes), a partial copy", path.display()));
                }
            }
            Ok(removed)
        })
    }
}

/// Whether no case's copied file has this hash.
fn unused(tx: &Transaction, hash: &str) -> rusqlite::Result<bool> {
    tx.query_row("SELECT count(*) = 0 FROM files WHERE hash = ?1 AND linked_path IS NULL", [hash], |r| r.get(0))
}
