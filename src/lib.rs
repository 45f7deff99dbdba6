pub mod mtc;
pub mod path;
