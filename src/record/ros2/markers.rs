//! `/markers`: the default format's `/scene` (obstacles, friction and speed
//! zones, the path line, the goal) as a `visualization_msgs/MarkerArray`,
//! one marker per primitive, so that both formats draw the same world from
//! one description ([`crate::record::scene`]). The namespace is the scene
//! entity's id without its index (`obstacle/3` → `obstacle`), the marker id
//! its index times 100 plus the primitive's place, so that each
//! republication replaces the last.

use foxglove::messages::{line_primitive, Color, Point3, Pose, SceneEntity, SceneUpdate, Vector3};

use super::types::{Header, Marker, MarkerArray, MarkerShape};

/// Height of a text marker, m.
const TEXT_HEIGHT: f64 = 0.12;

/// The markers of `scene`, stamped with `header`.
pub fn markers(scene: &SceneUpdate, header: &Header) -> MarkerArray {
    let mut out = Vec::new();
    for entity in &scene.entities {
        let (ns, index) = match entity.id.rsplit_once('/') {
            Some((ns, i)) => (ns.to_string(), i.parse::<i32>().unwrap_or(0)),
            None => (entity.id.clone(), 0),
        };
        for (place, mut marker) in primitives(entity).into_iter().enumerate() {
            marker.header = header.clone();
            marker.ns = ns.clone();
            marker.id = index * 100 + place as i32;
            out.push(marker);
        }
    }
    MarkerArray(out)
}

/// A marker of `shape` at `pose`, of `size` and `color`, not yet named.
fn marker(
    shape: MarkerShape,
    pose: Option<&Pose>,
    size: Option<&Vector3>,
    color: Option<&Color>,
) -> Marker {
    let (position, orientation) = pose.map_or(([0.0; 3], [0.0, 0.0, 0.0, 1.0]), |p| {
        let t = p.position.as_ref().map_or([0.0; 3], |v| [v.x, v.y, v.z]);
        let q = p
            .orientation
            .as_ref()
            .map_or([0.0, 0.0, 0.0, 1.0], |q| [q.x, q.y, q.z, q.w]);
        (t, q)
    });
    Marker {
        header: Header::default(),
        ns: String::new(),
        id: 0,
        shape,
        position,
        orientation,
        scale: size.map_or([1.0; 3], |s| [s.x, s.y, s.z]),
        color: color.map_or([1.0; 4], |c| {
            [c.r as f32, c.g as f32, c.b as f32, c.a as f32]
        }),
        points: Vec::new(),
        text: String::new(),
    }
}

fn points(points: &[Point3]) -> Vec<[f64; 3]> {
    points.iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// One marker per primitive of `e`, in a fixed order.
fn primitives(e: &SceneEntity) -> Vec<Marker> {
    let mut out = Vec::new();
    for c in &e.cubes {
        out.push(marker(
            MarkerShape::Cube,
            c.pose.as_ref(),
            c.size.as_ref(),
            c.color.as_ref(),
        ));
    }
    for c in &e.cylinders {
        out.push(marker(
            MarkerShape::Cylinder,
            c.pose.as_ref(),
            c.size.as_ref(),
            c.color.as_ref(),
        ));
    }
    for s in &e.spheres {
        out.push(marker(
            MarkerShape::Sphere,
            s.pose.as_ref(),
            s.size.as_ref(),
            s.color.as_ref(),
        ));
    }
    for l in &e.lines {
        let (shape, mut pts) = (line_shape(l.r#type), points(&l.points));
        if l.r#type == line_primitive::Type::LineLoop as i32 {
            // A loop is a strip back to its first point.
            pts.extend(pts.first().copied());
        }
        let width = Vector3 {
            x: l.thickness,
            y: 0.0,
            z: 0.0,
        };
        let mut m = marker(shape, l.pose.as_ref(), Some(&width), l.color.as_ref());
        m.points = pts;
        out.push(m);
    }
    for t in &e.triangles {
        let mut m = marker(
            MarkerShape::Triangles,
            t.pose.as_ref(),
            None,
            t.color.as_ref(),
        );
        m.points = points(&t.points);
        out.push(m);
    }
    for t in &e.texts {
        let height = Vector3 {
            x: 0.0,
            y: 0.0,
            z: TEXT_HEIGHT,
        };
        let mut m = marker(
            MarkerShape::Text,
            t.pose.as_ref(),
            Some(&height),
            t.color.as_ref(),
        );
        m.text = t.text.clone();
        out.push(m);
    }
    out
}

fn line_shape(kind: i32) -> MarkerShape {
    if kind == line_primitive::Type::LineList as i32 {
        MarkerShape::LineList
    } else {
        MarkerShape::LineStrip
    }
}
