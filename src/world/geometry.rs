//! The obstacles' solid geometry: one definition for validation (the
//! path's clearance), the physics (the colliders) and the scene (the drawn
//! boxes and cylinders), so that what `check` measures is what the robot
//! hits and what a viewer shows.

use parry2d::math::{Pose as ParryPose, Vector as ParryVector};
use parry2d::shape::{Ball, Cuboid, Shape};

use super::ObstacleSpec;

/// One solid piece of an obstacle, in the world frame (m, rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Solid {
    /// A rectangle: its centre, half extents along its own axes, and the
    /// angle of its first axis.
    Rectangle {
        /// Centre, m.
        centre: [f64; 2],
        /// Half length and half width, m.
        half: [f64; 2],
        /// Rotation, rad.
        angle: f64,
    },
    /// A disc.
    Disc {
        /// Centre, m.
        centre: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
}

/// The solids of `o`: a box is one rectangle, a circle one disc, and a
/// wall one rectangle per segment, as thick as the wall and lengthened by
/// its thickness so that the corners between segments close.
pub fn solids(o: &ObstacleSpec) -> Vec<Solid> {
    match *o {
        ObstacleSpec::Box {
            x,
            y,
            theta,
            length,
            width,
        } => vec![Solid::Rectangle {
            centre: [x, y],
            half: [length / 2.0, width / 2.0],
            angle: theta,
        }],
        ObstacleSpec::Circle { x, y, radius } => vec![Solid::Disc {
            centre: [x, y],
            radius,
        }],
        ObstacleSpec::Wall {
            ref points,
            thickness,
        } => points
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let length = (dx * dx + dy * dy).sqrt();
                Solid::Rectangle {
                    centre: [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0],
                    half: [length / 2.0 + thickness / 2.0, thickness / 2.0],
                    angle: dy.atan2(dx),
                }
            })
            .collect(),
    }
}

impl ObstacleSpec {
    /// The obstacle's kind as the world file spells it: `box`, `circle` or
    /// `wall`.
    pub fn kind(&self) -> &'static str {
        match self {
            ObstacleSpec::Box { .. } => "box",
            ObstacleSpec::Circle { .. } => "circle",
            ObstacleSpec::Wall { .. } => "wall",
        }
    }
}

impl Solid {
    /// The solid as a parry shape and its pose (f32, as the physics has it).
    pub fn shape(&self) -> (Box<dyn Shape>, ParryPose) {
        match *self {
            Solid::Rectangle {
                centre,
                half,
                angle,
            } => (
                Box::new(Cuboid::new(ParryVector::new(
                    half[0] as f32,
                    half[1] as f32,
                ))),
                ParryPose::new(
                    ParryVector::new(centre[0] as f32, centre[1] as f32),
                    angle as f32,
                ),
            ),
            Solid::Disc { centre, radius } => (
                Box::new(Ball::new(radius as f32)),
                ParryPose::new(ParryVector::new(centre[0] as f32, centre[1] as f32), 0.0),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_is_one_rectangle_per_segment_closing_its_corners() {
        let wall = ObstacleSpec::Wall {
            points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]],
            thickness: 0.1,
        };
        let parts = solids(&wall);
        assert_eq!(parts.len(), 2);
        let Solid::Rectangle {
            centre,
            half,
            angle,
        } = parts[1]
        else {
            panic!("{parts:?}");
        };
        assert_eq!(centre, [2.0, 0.5]);
        assert_eq!(half, [0.55, 0.05]);
        assert!((angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The corner (2, 0) lies inside both rectangles.
        for part in &parts {
            let (shape, pose) = part.shape();
            let d = shape.distance_to_point(&pose, ParryVector::new(2.0, 0.0), true);
            assert!(d <= 1e-6, "{part:?}: {d}");
        }
    }
}
