//! The targets a picture draws into besides its own, kept for the last two sizes drawn (the
//! viewer alternates a moving and a resting size, so neither is made again each frame): each
//! eye's for the composing stereo modes, the single-sample scratch a picture is drawn into
//! before FXAA, and the transparency targets.

use super::transparency::{Targets as OitTargets, Transparency};
use crate::offscreen::OffscreenTarget;
use crate::stereo::EyeTargets;
use crate::{GpuContext, RenderError};

/// How many of each kind are kept.
const KEPT: usize = 2;

#[derive(Default)]
pub(super) struct TargetCache {
    eyes: Vec<EyeTargets>,
    scratch: Vec<OffscreenTarget>,
    oit: Vec<OitTargets>,
}

/// Keeps `item` as the newest of at most [`KEPT`].
fn keep<T>(list: &mut Vec<T>, item: T) {
    if list.len() >= KEPT {
        list.remove(0);
    }
    list.push(item);
}

impl TargetCache {
    /// Both eyes' targets of `size` and `samples`, for the caller to hold while it draws.
    pub fn take_eyes(&mut self, ctx: &GpuContext, size: [u32; 2], samples: u32) -> Result<EyeTargets, RenderError> {
        match self.eyes.iter().position(|e| e.fits(size, samples)) {
            Some(i) => Ok(self.eyes.swap_remove(i)),
            None => EyeTargets::new(ctx, size, samples),
        }
    }

    pub fn put_eyes(&mut self, eyes: EyeTargets) {
        keep(&mut self.eyes, eyes);
    }

    /// A single-sample target of `size` to draw a picture into before FXAA.
    pub fn take_scratch(&mut self, ctx: &GpuContext, size: [u32; 2]) -> Result<OffscreenTarget, RenderError> {
        match self.scratch.iter().position(|t| t.size == size) {
            Some(i) => Ok(self.scratch.swap_remove(i)),
            None => OffscreenTarget::new(ctx, size, 1),
        }
    }

    pub fn put_scratch(&mut self, scratch: OffscreenTarget) {
        keep(&mut self.scratch, scratch);
    }

    /// The transparency targets for pictures of `size` and `samples`.
    pub fn oit(&mut self, ctx: &GpuContext, size: [u32; 2], samples: u32, pipelines: &Transparency) -> OitTargets {
        if let Some(t) = self.oit.iter().find(|t| t.size == size && t.samples == samples) {
            return t.clone();
        }
        let t = OitTargets::new(ctx, size, samples, pipelines);
        keep(&mut self.oit, t.clone());
        t
    }
}
