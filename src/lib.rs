pub mod mtc;
