//! What a click in the view does (the Mark menu's and the Annotations panel's tool): its own
//! module, as actions name it and the annotations act on it.

/// What a click in the view does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Tool {
    /// Clicks select landmarks; drags turn the model.
    #[default]
    Look,
    Landmark,
    Distance,
    SurfaceDistance,
    Diameter,
    Angle,
}

impl Tool {
    pub const ALL: [Tool; 6] =
        [Tool::Look, Tool::Landmark, Tool::Distance, Tool::SurfaceDistance, Tool::Diameter, Tool::Angle];

    pub fn label(self) -> &'static str {
        match self {
            Tool::Look => "Look (clicks select landmarks)",
            Tool::Landmark => "Place landmarks",
            Tool::Distance => "Measure a straight distance (two clicks)",
            Tool::SurfaceDistance => "Measure a distance along the surface (two clicks)",
            Tool::Diameter => "Measure the vessel's diameter (one click)",
            Tool::Angle => "Measure an angle (three clicks, the vertex second)",
        }
    }

    pub(crate) fn points(self) -> usize {
        match self {
            Tool::Look => 0,
            Tool::Landmark | Tool::Diameter => 1,
            Tool::Distance | Tool::SurfaceDistance => 2,
            Tool::Angle => 3,
        }
    }
}
