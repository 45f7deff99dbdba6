pub mod mtc;
pub mod path;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod steer;
pub mod world;
