//! `/scene`: the world's obstacles, friction zones, the fixed path and the
//! goal as one Foxglove `SceneUpdate`, in the `world` frame.
//!
//! Obstacles are drawn [`OBSTACLE_HEIGHT`] tall so a 3D view shows them;
//! friction zones are filled polygons on the ground with their coefficient
//! as a label; speed zones are purple, a polygon filled on the ground or a
//! stretch as a wide band along the path, labelled with their limit.
//! Entity ids are stable (`obstacle/3`, `friction_zone/0`, `speed_zone/1`,
//! `path`, `goal`), so each republication replaces the last one.

use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, LinePrimitive, Point3, Pose, SceneEntity, SceneUpdate,
    SpherePrimitive, TextPrimitive, TriangleListPrimitive, Vector3,
};

use super::pose;
use crate::world::geometry::{self, Solid};
use crate::world::{DisturbanceSpec, ObstacleSpec, World};

/// Height obstacles are drawn with, m.
pub const OBSTACLE_HEIGHT: f64 = 0.3;
/// Spacing of the path line's points, m.
pub const PATH_LINE_SPACING: f64 = 0.05;

const OBSTACLE_COLOR: Color = Color {
    r: 0.55,
    g: 0.55,
    b: 0.6,
    a: 1.0,
};
const ZONE_COLOR: Color = Color {
    r: 0.2,
    g: 0.5,
    b: 1.0,
    a: 0.35,
};
const SPEED_ZONE_COLOR: Color = Color {
    r: 0.6,
    g: 0.3,
    b: 0.8,
    a: 0.35,
};
/// Width of a stretch speed zone's band along the path, m.
const SPEED_BAND_WIDTH: f64 = 0.15;
const PATH_COLOR: Color = Color {
    r: 0.1,
    g: 0.8,
    b: 0.3,
    a: 1.0,
};
const GOAL_COLOR: Color = Color {
    r: 0.9,
    g: 0.2,
    b: 0.2,
    a: 0.8,
};

/// The id of a `/scene` entity: written here, read back by
/// [`read`](super::read).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneId {
    /// The `i`-th obstacle of the world file.
    Obstacle(usize),
    /// The `i`-th friction zone.
    FrictionZone(usize),
    /// The `i`-th speed zone.
    SpeedZone(usize),
    /// The path.
    Path,
    /// The goal.
    Goal,
}

impl std::fmt::Display for SceneId {
    /// `obstacle/3`, `friction_zone/0`, `speed_zone/1`, `path`, `goal`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SceneId::Obstacle(i) => write!(f, "obstacle/{i}"),
            SceneId::FrictionZone(i) => write!(f, "friction_zone/{i}"),
            SceneId::SpeedZone(i) => write!(f, "speed_zone/{i}"),
            SceneId::Path => f.write_str("path"),
            SceneId::Goal => f.write_str("goal"),
        }
    }
}

impl std::str::FromStr for SceneId {
    type Err = String;

    fn from_str(id: &str) -> Result<SceneId, String> {
        let indexed = |prefix: &str| {
            id.strip_prefix(prefix)
                .and_then(|rest| rest.strip_prefix('/'))
                .and_then(|i| i.parse().ok())
        };
        match id {
            "path" => return Ok(SceneId::Path),
            "goal" => return Ok(SceneId::Goal),
            _ => {}
        }
        if let Some(i) = indexed("obstacle") {
            Ok(SceneId::Obstacle(i))
        } else if let Some(i) = indexed("friction_zone") {
            Ok(SceneId::FrictionZone(i))
        } else if let Some(i) = indexed("speed_zone") {
            Ok(SceneId::SpeedZone(i))
        } else {
            Err(format!("{id:?} is not a scene entity of ours"))
        }
    }
}

fn entity(id: SceneId, metadata: &[(&str, String)]) -> SceneEntity {
    SceneEntity {
        timestamp: None,
        frame_id: "world".into(),
        id: id.to_string(),
        lifetime: None,
        frame_locked: false,
        metadata: metadata
            .iter()
            .map(|(k, v)| foxglove::messages::KeyValuePair {
                key: (*k).into(),
                value: v.clone(),
            })
            .collect(),
        ..Default::default()
    }
}

fn raised(x: f64, y: f64, z: f64, theta: f64) -> Pose {
    let mut p = pose(x, y, theta);
    if let Some(position) = p.position.as_mut() {
        position.z = z;
    }
    p
}

fn point(p: [f64; 2], z: f64) -> Point3 {
    Point3 {
        x: p[0],
        y: p[1],
        z,
    }
}

/// Triangles filling `polygon` (ear clipping by parry2d), or none for a
/// degenerate or self-intersecting one, which is then drawn as an outline
/// only.
fn fill(polygon: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let signed_area: f64 = polygon
        .iter()
        .zip(polygon.iter().cycle().skip(1))
        .map(|(a, b)| a[0] * b[1] - b[0] * a[1])
        .sum::<f64>()
        / 2.0;
    if polygon.len() < 3 || signed_area.abs() < 1e-9 {
        return Vec::new();
    }
    // Ear clipping wants counter-clockwise vertices.
    let mut ccw: Vec<[f64; 2]> = polygon.to_vec();
    if signed_area < 0.0 {
        ccw.reverse();
    }
    let vertices = ccw
        .iter()
        .map(|p| parry2d::math::Vector::new(p[0] as f32, p[1] as f32))
        .collect();
    match parry2d::shape::TriMesh::from_polygon(vertices) {
        Some(mesh) => mesh
            .indices()
            .iter()
            .flat_map(|t| t.map(|i| ccw[i as usize]))
            .collect(),
        None => Vec::new(),
    }
}

/// The scene of `world`, with its entities' timestamps unset.
pub fn scene(world: &World) -> SceneUpdate {
    let mut entities = Vec::new();
    for (i, obstacle) in world.spec.obstacles.iter().enumerate() {
        entities.push(obstacle_entity(i, obstacle));
    }
    let zones = world.spec.disturbances.iter().filter_map(|d| match d {
        DisturbanceSpec::FrictionZone { polygon, friction } => Some((polygon, *friction)),
        _ => None,
    });
    for (i, (polygon, friction)) in zones.enumerate() {
        entities.push(filled_zone(
            polygon,
            ZONE_COLOR,
            format!("μ = {friction}"),
            entity(
                SceneId::FrictionZone(i),
                &[("friction", friction.to_string())],
            ),
        ));
    }
    entities.extend(speed_zones(world));
    entities.push(SceneEntity {
        lines: vec![LinePrimitive {
            r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
            pose: Some(pose(0.0, 0.0, 0.0)),
            thickness: 0.03,
            scale_invariant: false,
            points: world
                .path
                .samples(PATH_LINE_SPACING)
                .into_iter()
                .map(|(_, p)| point([p.x, p.y], 0.003))
                .collect(),
            color: Some(PATH_COLOR),
            ..Default::default()
        }],
        ..entity(
            SceneId::Path,
            &[("length_m", format!("{:.3}", world.path.length()))],
        )
    });
    let goal = world.path.point(world.goal_s);
    entities.push(SceneEntity {
        spheres: vec![SpherePrimitive {
            pose: Some(raised(goal.x, goal.y, 0.05, 0.0)),
            size: Some(Vector3 {
                x: 0.1,
                y: 0.1,
                z: 0.1,
            }),
            color: Some(GOAL_COLOR),
        }],
        ..entity(SceneId::Goal, &[("s_m", format!("{:.3}", world.goal_s))])
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// `obstacle/i`: the obstacle's solids ([`geometry::solids`], the
/// colliders' own geometry) as boxes and cylinders [`OBSTACLE_HEIGHT`] tall.
fn obstacle_entity(i: usize, obstacle: &ObstacleSpec) -> SceneEntity {
    let z = OBSTACLE_HEIGHT / 2.0;
    let mut e = entity(SceneId::Obstacle(i), &[("shape", obstacle.kind().into())]);
    for solid in geometry::solids(obstacle) {
        match solid {
            Solid::Rectangle {
                centre,
                half,
                angle,
            } => e.cubes.push(CubePrimitive {
                pose: Some(raised(centre[0], centre[1], z, angle)),
                size: Some(Vector3 {
                    x: 2.0 * half[0],
                    y: 2.0 * half[1],
                    z: OBSTACLE_HEIGHT,
                }),
                color: Some(OBSTACLE_COLOR),
            }),
            Solid::Disc { centre, radius } => e.cylinders.push(CylinderPrimitive {
                pose: Some(raised(centre[0], centre[1], z, 0.0)),
                size: Some(Vector3 {
                    x: 2.0 * radius,
                    y: 2.0 * radius,
                    z: OBSTACLE_HEIGHT,
                }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: Some(OBSTACLE_COLOR),
            }),
        }
    }
    e
}

/// `base` with `polygon` filled and outlined in `color` on the ground and
/// `label` over its centre.
fn filled_zone(
    polygon: &[[f64; 2]],
    color: Color,
    label: String,
    base: SceneEntity,
) -> SceneEntity {
    let n = polygon.len() as f64;
    let centre = polygon
        .iter()
        .fold([0.0, 0.0], |c, p| [c[0] + p[0] / n, c[1] + p[1] / n]);
    SceneEntity {
        triangles: vec![TriangleListPrimitive {
            pose: Some(pose(0.0, 0.0, 0.0)),
            points: fill(polygon).into_iter().map(|p| point(p, 0.001)).collect(),
            color: Some(color),
            ..Default::default()
        }],
        lines: vec![outline(
            foxglove::messages::line_primitive::Type::LineLoop,
            polygon.iter().map(|p| point(*p, 0.002)).collect(),
            0.02,
            color,
        )],
        texts: vec![label_at(centre, label, color)],
        ..base
    }
}

fn outline(
    kind: foxglove::messages::line_primitive::Type,
    points: Vec<Point3>,
    thickness: f64,
    color: Color,
) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(pose(0.0, 0.0, 0.0)),
        thickness,
        scale_invariant: false,
        points,
        color: Some(color),
        ..Default::default()
    }
}

fn label_at(at: [f64; 2], text: String, color: Color) -> TextPrimitive {
    TextPrimitive {
        pose: Some(raised(at[0], at[1], 0.05, 0.0)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(Color { a: 1.0, ..color }),
        text,
    }
}

/// `speed_zone/k`: a polygon zone filled on the ground, a stretch zone as a
/// wide band along its stretch of the path; both labelled `≤ v_max m/s`.
fn speed_zones(world: &World) -> impl Iterator<Item = SceneEntity> + '_ {
    world.spec.speed_zones.iter().enumerate().map(|(k, z)| {
        let base = entity(SceneId::SpeedZone(k), &[("v_max", z.v_max.to_string())]);
        let label = format!("≤ {} m/s", z.v_max);
        if let Some(polygon) = &z.polygon {
            return filled_zone(polygon, SPEED_ZONE_COLOR, label, base);
        }
        let stretches = world.speed_zones.iter().filter(|st| st.zone == k);
        let lines: Vec<LinePrimitive> = stretches
            .map(|st| {
                let n = (((st.s_end - st.s_start) / PATH_LINE_SPACING).ceil() as usize).max(1);
                let points = (0..=n)
                    .map(|i| {
                        world
                            .path
                            .point(st.s_start + (st.s_end - st.s_start) * i as f64 / n as f64)
                    })
                    .map(|p| point([p.x, p.y], 0.002))
                    .collect();
                outline(
                    foxglove::messages::line_primitive::Type::LineStrip,
                    points,
                    SPEED_BAND_WIDTH,
                    SPEED_ZONE_COLOR,
                )
            })
            .collect();
        let middle = z.s_start.zip(z.s_end).map_or(0.0, |(a, b)| 0.5 * (a + b));
        let at = world.path.point(middle);
        SceneEntity {
            texts: vec![label_at([at.x, at.y], label, SPEED_ZONE_COLOR)],
            lines,
            ..base
        }
    })
}

#[cfg(test)]
mod tests {
    use super::fill;

    #[test]
    fn fill_triangulates_either_orientation_and_skips_degenerate_polygons() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let area = |t: &[[f64; 2]]| -> f64 {
            t.chunks(3)
                .map(|v| {
                    ((v[1][0] - v[0][0]) * (v[2][1] - v[0][1])
                        - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1]))
                        .abs()
                        / 2.0
                })
                .sum()
        };
        let ccw = fill(&square);
        assert_eq!(ccw.len(), 6);
        assert!((area(&ccw) - 1.0).abs() < 1e-9);
        let mut clockwise = square;
        clockwise.reverse();
        assert!((area(&fill(&clockwise)) - 1.0).abs() < 1e-9);
        // An L shape: not convex, area 3.
        let l = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        assert!((area(&fill(&l)) - 3.0).abs() < 1e-6);
        assert!(fill(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).is_empty());
    }
}
