//! ROS 2 bags of runs: what `itersteer run --ros2` writes for `ros2 bag
//! play`, RViz, PlotJuggler's ROS 2 plugins and every rosbag2 reader, beside
//! the default format's Protobuf recording.
//!
//! - [`cdr`]: the CDR encoding of the messages;
//! - [`schema`]: message types as data, their `ros2msg` schema text and
//!   RIHS01 type hash;
//! - [`types`]: the standard messages used (`/clock`, `/tf`, `/odom`,
//!   `/cmd_vel`, `nav_msgs/Path`, markers, `/rosout`);
//! - [`itersteer`]: the `itersteer_msgs` package for the rest (the plan's
//!   profile, the planner's statistics, the limit checks, ...), shipped as
//!   `.msg` files in `ros2/itersteer_msgs`;
//! - [`markers`]: the world as markers, from the same scene as `/scene`;
//! - [`bag`]: the bag itself, for Humble or Jazzy ([`Distro`]).
//!
//! Frames follow REP 105: `map → odom` is the identity on `/tf_static` (the
//! simulation does not drift), `odom → base_link` the true pose on `/tf`.
//! Time is simulated, from 0, as in the default format; `/clock` carries it
//! for `use_sim_time`.

pub mod bag;
pub mod cdr;
pub mod decode;
pub mod itersteer;
pub mod markers;
pub mod schema;
pub mod types;

pub use bag::{bag_file, BagError, BagInfo, BagTopic, BagWriter, Distro};
