//! What a run records into a ROS 2 bag and when: the [`Recorder`] that
//! turns the loop's records into [`BagWriter`] messages. Its periods and
//! contents are the default format's ([`super::McapRecorder`]): the same
//! messages built by the same functions, in the types ROS 2 tools know.

use std::io::{Seek, Write};

use super::mcap::{event_line, metadata_entries, planner_stats, replan_log, StepMessages};
use super::{Event, Recorder, ReplanRecord, StepRecord};
use crate::record::messages::PlannerTiming;
use crate::record::ros2::markers::markers;
use crate::record::ros2::types::{
    Clock, Header, Log, Marker, MarkerShape, Odometry, Path, Pose, TfMessage, Time, TwistStamped,
};
use crate::record::ros2::{BagInfo, BagTopic, BagWriter, Distro};
use crate::record::{
    plan_poses, plan_profile, scene, timestamp, well_known, LogLevel, Mirror, RecordError,
    RecordSettings, PATH_POSE_SPACING,
};
use crate::scenario::{RunSummary, Verdict};
use crate::steer::ReplanOutcome;
use crate::world::World;

/// The topics a bag of a run has: all but `/planner/timing` unless asked.
pub fn bag_topics(settings: &RecordSettings) -> Vec<BagTopic> {
    BagTopic::ALL
        .into_iter()
        .filter(|&t| t != BagTopic::PlannerTiming || settings.solve_times)
        .collect()
}

/// Records a run into the MCAP file of a ROS 2 bag.
pub struct Ros2Recorder<W: Write + Seek> {
    bag: BagWriter<W>,
    sample_steps: u64,
    scene_steps: u64,
    limits: crate::mtc::Limits,
    settings: RecordSettings,
    path: crate::path::Path,
    path_poses: Vec<Pose>,
    markers: crate::record::ros2::types::MarkerArray,
}

/// `rcl_interfaces/Log`'s level of a log line.
fn ros_level(level: LogLevel) -> u8 {
    match level {
        LogLevel::Debug => 10,
        LogLevel::Info => 20,
        LogLevel::Warning => 30,
        LogLevel::Error => 40,
    }
}

impl<W: Write + Seek> Ros2Recorder<W> {
    /// Starts the bag file `file` (its name in the bag) of `world` for
    /// `distro` in `sink`.
    pub fn new(
        sink: W,
        file: &str,
        (world, seed): (&World, u64),
        distro: Distro,
        settings: RecordSettings,
    ) -> Result<Self, RecordError> {
        let dt = world.spec.sim.dt;
        let steps = |period: f64| ((period / dt).round() as u64).max(1);
        let path_poses = world
            .path
            .samples(PATH_POSE_SPACING)
            .into_iter()
            .map(|(s, p)| Pose {
                x: p.x,
                y: p.y,
                theta: world.path.heading(s),
            })
            .collect();
        let mut all = markers(&scene(world), &Header::new(0, "map"));
        all.0.push(footprint(world));
        Ok(Self {
            bag: BagWriter::new(
                sink,
                file,
                distro,
                &bag_topics(&settings),
                (world, seed, &settings),
            )?,
            settings,
            sample_steps: steps(settings.sample_period),
            scene_steps: steps(settings.scene_period),
            limits: world.limits(),
            path: world.path.clone(),
            path_poses,
            markers: all,
        })
    }

    /// Hands every message from now on to `mirror` as well (the live
    /// server), with the bytes the file gets.
    pub fn with_mirror(mut self, mirror: Box<dyn Mirror>) -> Self {
        self.bag.set_mirror(mirror);
        self
    }

    /// Simulated time of the latest message, s.
    pub fn last_time(&self) -> f64 {
        self.bag.last_ns() as f64 * 1e-9
    }

    /// Finishes the file; hands back the sink and the bag's [`BagInfo`]
    /// for `metadata.yaml`.
    pub fn finish(self, summary: &RunSummary) -> Result<(W, BagInfo), RecordError> {
        let entries = metadata_entries(summary, &self.settings);
        let verdict = summary.verdict();
        self.bag.finish(summary.outcome.reason(), verdict, entries)
    }

    /// Finishes the file of a run that failed part-way with `reason`.
    pub fn abort(mut self, reason: &str) -> Result<(W, BagInfo), RecordError> {
        let ns = self.bag.last_ns();
        self.log(ns, LogLevel::Error, "run", format!("run aborted: {reason}"));
        let stopped = format!("error: {reason}");
        let verdict = Verdict::Error;
        self.bag.finish(&stopped, verdict, Default::default())
    }

    fn log(&mut self, ns: u64, level: LogLevel, name: &str, msg: String) {
        let line = Log {
            stamp: Time::from_ns(ns),
            level: ros_level(level),
            name: name.into(),
            msg,
        };
        self.bag.write(BagTopic::Rosout, ns, &line);
    }

    /// `/path`, `/markers` and `/tf_static` at `ns`: republished so that a
    /// player seeking anywhere has them.
    fn write_world(&mut self, ns: u64) {
        let header = Header::new(ns, "map");
        let path = Path {
            header: header.clone(),
            poses: self.path_poses.clone(),
        };
        self.bag.write(BagTopic::Path, ns, &path);
        let mut markers = self.markers.clone();
        markers
            .0
            .iter_mut()
            .for_each(|m| m.header.stamp = header.stamp);
        self.bag.write(BagTopic::Markers, ns, &markers);
        let identity = TfMessage(vec![(header, "odom", Pose::default())]);
        self.bag.write(BagTopic::TfStatic, ns, &identity);
    }
}

/// The robot's outline in `base_link`, as a closed line.
fn footprint(world: &World) -> Marker {
    let outline = well_known::footprint(&world.spec.robot.footprint);
    Marker {
        header: Header::new(0, "base_link"),
        ns: "footprint".into(),
        id: 0,
        shape: MarkerShape::LineStrip,
        position: [0.0; 3],
        orientation: [0.0, 0.0, 0.0, 1.0],
        scale: [0.01, 0.0, 0.0],
        color: [1.0, 0.6, 0.1, 1.0],
        points: outline.iter().map(|&[x, y]| [x, y, 0.01]).collect(),
        text: String::new(),
    }
}

impl<W: Write + Seek> Recorder for Ros2Recorder<W> {
    fn step(&mut self, r: &StepRecord) {
        let (ns, _) = timestamp(r.t);
        if r.step % self.scene_steps == 0 {
            self.write_world(ns);
        }
        if r.step % self.sample_steps != 0 {
            return;
        }
        self.bag
            .write(BagTopic::Clock, ns, &Clock(Time::from_ns(ns)));
        let p = r.truth.pose;
        let truth = Pose {
            x: p.x,
            y: p.y,
            theta: p.theta,
        };
        let odom = Header::new(ns, "odom");
        self.bag.write(
            BagTopic::Tf,
            ns,
            &TfMessage(vec![(odom.clone(), "base_link", truth)]),
        );
        self.bag.write(
            BagTopic::Odom,
            ns,
            &Odometry {
                header: odom.clone(),
                child_frame_id: "base_link",
                pose: truth,
                pose_variance: [0.0; 6],
                twist: [r.truth.v_forward, r.truth.v_lateral, r.truth.omega],
                twist_variance: [0.0; 6],
            },
        );
        let e = &r.estimate;
        let [_, std_v, _] = e.std();
        self.bag.write(
            BagTopic::OdomEstimate,
            ns,
            &Odometry {
                header: odom,
                child_frame_id: "base_link",
                pose: Pose {
                    x: e.pose.x,
                    y: e.pose.y,
                    theta: e.pose.theta,
                },
                pose_variance: [0.0; 6],
                // The estimator estimates along the path: forward velocity
                // only, no yaw rate.
                twist: [e.v, 0.0, 0.0],
                twist_variance: [std_v * std_v, 0.0, 0.0, 0.0, 0.0, 0.0],
            },
        );
        let m = StepMessages::of(r, &self.limits);
        self.bag.write(
            BagTopic::CmdVel,
            ns,
            &TwistStamped {
                header: Header::new(ns, "base_link"),
                twist: [m.command.v, 0.0, m.command.omega],
            },
        );
        self.bag.write(BagTopic::State, ns, &m.state);
        self.bag.write(BagTopic::Limits, ns, &m.limits);
        self.bag.write(BagTopic::Estimate, ns, &m.estimate);
        self.bag.write(BagTopic::Tracking, ns, &m.tracking);
    }

    fn replan(&mut self, r: &ReplanRecord) {
        let (ns, _) = timestamp(r.t);
        let rp = r.replan;
        if let Some((level, text)) = replan_log(rp) {
            self.log(ns, level, "supervisor", text);
        }
        let search = r.active.as_ref().and_then(|a| a.search);
        self.bag
            .write(BagTopic::PlannerStats, ns, &planner_stats(r.t, rp, search));
        let timing = PlannerTiming {
            t: r.t,
            solve_time_ms: r.solve_time.as_secs_f64() * 1e3,
        };
        self.bag.write(BagTopic::PlannerTiming, ns, &timing);
        if let (ReplanOutcome::Planned { .. } | ReplanOutcome::Degraded { .. }, Some(active)) =
            (&rp.outcome, &r.active)
        {
            let (to_goal, kf_star) = active.to_goal();
            if let Some(profile) = plan_profile(r.t, &to_goal, kf_star) {
                self.bag.write(BagTopic::PlanProfile, ns, &profile);
            }
            let poses = plan_poses(&self.path, &to_goal)
                .into_iter()
                .map(|[x, y, theta]| Pose { x, y, theta })
                .collect();
            let path = Path {
                header: Header::new(ns, "map"),
                poses,
            };
            self.bag.write(BagTopic::PlanPath, ns, &path);
        }
    }

    fn event(&mut self, e: &Event) {
        let (ns, _) = timestamp(e.time());
        let (level, name, message) = event_line(e);
        self.log(ns, level, name, message);
    }
}
