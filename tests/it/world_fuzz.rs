//! Fuzz-style: random bytes and random mutations of the shipped worlds
//! never make world parsing, validation or its facts panic.

use std::panic::{catch_unwind, AssertUnwindSafe};

use itersteer::world::World;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn shipped() -> Vec<String> {
    let mut texts: Vec<(String, String)> =
        std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| {
                (
                    p.display().to_string(),
                    std::fs::read_to_string(&p).unwrap(),
                )
            })
            .collect();
    texts.sort();
    texts.into_iter().map(|(_, t)| t).collect()
}

/// Parses, validates and gathers the facts; returns whether it was accepted.
fn check_does_not_panic(text: &str) -> bool {
    catch_unwind(AssertUnwindSafe(|| match World::parse(text, "fuzz.toml") {
        Ok(world) => {
            let _ = world.facts();
            true
        }
        Err(e) => {
            assert!(e.to_string().starts_with("fuzz.toml"), "{e}");
            false
        }
    }))
    .unwrap_or_else(|_| panic!("panicked on:\n{text}"))
}

const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e308",
    "-1e308",
    "1e-320",
    "\"x\"",
    "[]",
    "[[]]",
    "{}",
    "true",
    "[1.0]",
    "[0.0, 0.0]",
    "4294967296",
    "-0.0",
    "[[0.0, 0.0]]",
    "\"box\"",
    "\"wall\"",
    "=",
    "[",
    "]",
];

fn mutate(rng: &mut ChaCha8Rng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for _ in 0..rng.random_range(1..4) {
        if lines.is_empty() {
            break;
        }
        let i = rng.random_range(0..lines.len());
        match rng.random_range(0..6) {
            0 => {
                lines.remove(i);
            }
            1 => {
                let copy = lines[i].clone();
                lines.insert(i, copy);
            }
            2 => {
                // Replace the value of a `key = value` line.
                if let Some((key, _)) = lines[i].split_once('=') {
                    let token = TOKENS[rng.random_range(0..TOKENS.len())];
                    lines[i] = format!("{key}= {token}");
                }
            }
            3 => {
                // Replace one number anywhere on the line.
                let line = lines[i].clone();
                let digits: Vec<usize> = line
                    .char_indices()
                    .filter(|(_, c)| c.is_ascii_digit())
                    .map(|(k, _)| k)
                    .collect();
                if !digits.is_empty() {
                    let k = digits[rng.random_range(0..digits.len())];
                    let token = TOKENS[rng.random_range(0..TOKENS.len())];
                    lines[i] = format!("{}{}{}", &line[..k], token, &line[k + 1..]);
                }
            }
            4 => {
                let cut = rng.random_range(0..=lines[i].len());
                let cut = (0..=cut)
                    .rev()
                    .find(|c| lines[i].is_char_boundary(*c))
                    .unwrap_or(0);
                lines[i].truncate(cut);
            }
            _ => {
                let j = rng.random_range(0..lines.len());
                lines.swap(i, j);
            }
        }
    }
    lines.join("\n")
}

#[test]
fn random_bytes_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2000 {
        let len = rng.random_range(0..200);
        let bytes: Vec<u8> = (0..len).map(|_| rng.random()).collect();
        let text = String::from_utf8_lossy(&bytes);
        check_does_not_panic(&text);
    }
}

#[test]
fn mutated_shipped_worlds_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let worlds = shipped();
    let mut accepted = 0;
    for _ in 0..3000 {
        let base = &worlds[rng.random_range(0..worlds.len())];
        if check_does_not_panic(&mutate(&mut rng, base)) {
            accepted += 1;
        }
    }
    // Some mutations (a duplicated comment, a swapped blank line) are harmless.
    assert!(accepted > 0 && accepted < 3000, "{accepted}");
}
