//! One obstacle geometry: the colliders the robot can hit, the boxes and
//! cylinders `/scene` draws, and the clearance `check` measures all come
//! from `world::geometry::solids`, and agree on every shipped world and on
//! a world with one obstacle of each kind.

use std::f64::consts::{PI, TAU};
use std::path::Path;

use itersteer::record::scene;
use itersteer::sim::Sim;
use itersteer::world::geometry::{solids, Solid};
use itersteer::world::World;

const BASE: &str = include_str!("../fixtures/base_world.toml");

/// Off the base world's path: a turned box, a circle and a bent wall.
const ONE_OF_EACH: &str = r#"
[[obstacles]]
shape = "box"
x = 5.0
y = -1.5
theta = 4.0
length = 1.0
width = 0.4

[[obstacles]]
shape = "circle"
x = 2.0
y = -1.5
radius = 0.3

[[obstacles]]
shape = "wall"
points = [[6.0, 3.0], [8.0, 3.0], [8.0, 4.0]]
thickness = 0.1
"#;

fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

fn same(a: &Solid, b: &Solid) -> bool {
    let close = |x: f64, y: f64| (x - y).abs() < 1e-5;
    match (a, b) {
        (
            Solid::Rectangle {
                centre: c1,
                half: h1,
                angle: a1,
            },
            Solid::Rectangle {
                centre: c2,
                half: h2,
                angle: a2,
            },
        ) => {
            (0..2).all(|i| close(c1[i], c2[i]) && close(h1[i], h2[i]))
                && (angle_gap(*a1, *a2) < 1e-5
                    // A rectangle turned by π is the same rectangle.
                    || angle_gap(*a1, *a2 + PI) < 1e-5)
        }
        (
            Solid::Disc {
                centre: c1,
                radius: r1,
            },
            Solid::Disc {
                centre: c2,
                radius: r2,
            },
        ) => close(c1[0], c2[0]) && close(c1[1], c2[1]) && close(*r1, *r2),
        _ => false,
    }
}

fn worlds() -> Vec<World> {
    let mut out: Vec<World> = itersteer::scenario::sweep::world_files(Path::new("worlds"))
        .unwrap()
        .iter()
        .map(|f| World::load(f).unwrap())
        .filter(|w| !w.spec.obstacles.is_empty())
        .collect();
    assert!(
        out.len() >= 2,
        "shipped worlds with obstacles: {}",
        out.len()
    );
    out.push(World::parse(&format!("{BASE}{ONE_OF_EACH}"), "one_of_each.toml").unwrap());
    out
}

#[test]
fn colliders_are_the_obstacles_solids() {
    for w in worlds() {
        let expected: Vec<Solid> = w.spec.obstacles.iter().flat_map(solids).collect();
        let built = Sim::new(&w).obstacle_solids();
        assert_eq!(built.len(), expected.len(), "{}", w.file);
        for (b, e) in built.iter().zip(&expected) {
            assert!(same(b, e), "{}: collider {b:?}, solid {e:?}", w.file);
        }
    }
}

#[test]
fn scene_draws_the_obstacles_solids() {
    for w in worlds() {
        let update = scene(&w);
        for (k, o) in w.spec.obstacles.iter().enumerate() {
            let id = format!("obstacle/{k}");
            let e = update.entities.iter().find(|e| e.id == id).unwrap();
            let mut drawn: Vec<Solid> = Vec::new();
            for cube in &e.cubes {
                let (p, size) = (cube.pose.unwrap(), cube.size.unwrap());
                let (pos, q) = (p.position.unwrap(), p.orientation.unwrap());
                drawn.push(Solid::Rectangle {
                    centre: [pos.x, pos.y],
                    half: [size.x / 2.0, size.y / 2.0],
                    angle: 2.0 * q.z.atan2(q.w),
                });
            }
            for c in &e.cylinders {
                let (pos, size) = (c.pose.unwrap().position.unwrap(), c.size.unwrap());
                drawn.push(Solid::Disc {
                    centre: [pos.x, pos.y],
                    radius: size.x / 2.0,
                });
            }
            let expected = solids(o);
            assert_eq!(drawn.len(), expected.len(), "{} {id}", w.file);
            for (d, s) in drawn.iter().zip(&expected) {
                assert!(same(d, s), "{} {id}: drawn {d:?}, solid {s:?}", w.file);
            }
        }
    }
}

#[test]
fn clearance_is_the_distance_from_the_path_to_the_colliders() {
    for w in worlds() {
        let (d, s, k) = w.facts().min_clearance.unwrap();
        let p = w.path.point(s);
        // The distance from that path point to obstacle k's colliders.
        let first: usize = w.spec.obstacles[..k].iter().map(|o| solids(o).len()).sum();
        let parts = solids(&w.spec.obstacles[k]).len();
        let colliders = Sim::new(&w).obstacle_solids();
        let nearest = colliders[first..first + parts]
            .iter()
            .map(|c| {
                let (shape, pose) = c.shape();
                let point = parry2d::math::Vector::new(p.x as f32, p.y as f32);
                shape.distance_to_point(&pose, point, true) as f64
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            (nearest - d).abs() < 1e-4,
            "{}: clearance {d}, collider distance {nearest}",
            w.file
        );
    }
}
