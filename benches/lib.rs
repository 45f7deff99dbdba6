//! Nothing: the package is its bench targets (`cargo bench --bench NAME`
//! from the workspace root). Cargo needs a target that is not a bench.
