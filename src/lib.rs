pub mod mtc;
pub mod path;
pub mod world;
