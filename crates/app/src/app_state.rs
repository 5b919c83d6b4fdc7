//! What the viewer is showing and how, apart from the window, the GPU and the workers that
//! [`crate::VenaApp`] owns: the settings, the models, the scene, the messages for the user and
//! the queue of actions. Features are handed this state (not the app) to read and to ask things
//! of, so each can be drawn and polled while the others are borrowed.

use std::time::Instant;

use crate::bindings::Action;
use crate::models::Models;
use crate::scene::Scene;
use crate::settings::{Settings, SettingsStore};

pub struct AppState {
    pub settings: Settings,
    pub(crate) store: SettingsStore,
    /// The camera and the model's place, once a model is open.
    pub scene: Option<Scene>,
    pub models: Models,
    /// Messages for the user: errors stay until dismissed.
    pub errors: Vec<String>,
    pub notices: Vec<(String, Instant)>,
    /// What the user asked for this frame, carried out once per frame (actions.rs).
    pub(crate) actions: Vec<Action>,
}

impl AppState {
    pub fn new(settings: Settings, store: SettingsStore) -> AppState {
        AppState {
            settings,
            store,
            scene: None,
            models: Models::default(),
            errors: Vec::new(),
            notices: Vec::new(),
            actions: Vec::new(),
        }
    }

    /// Asks for an action: it is carried out where the frame drains the queue (this frame, when
    /// it is pushed before the 3D view is laid out; else the next).
    pub fn push(&mut self, action: Action) {
        self.actions.push(action);
    }

    /// Shows what a job said: errors stay, notices go after a while.
    pub(crate) fn report(&mut self, events: impl IntoIterator<Item = crate::model::Event>) {
        for event in events {
            match event {
                crate::model::Event::Error(e) => self.errors.push(e),
                crate::model::Event::Notice(n) => self.notify(n),
                crate::model::Event::Opened => {}
            }
        }
    }

    pub(crate) fn notify(&mut self, text: impl Into<String>) {
        self.notices.push((text.into(), Instant::now()));
    }

    /// The model on screen.
    pub fn shown(&self) -> Option<&crate::model::Model> {
        self.models.shown()
    }

    pub fn save_settings(&mut self) {
        if let Err(e) = self.store.save(&self.settings) {
            eprintln!("vena: could not save the settings: {e}");
        }
    }
}
