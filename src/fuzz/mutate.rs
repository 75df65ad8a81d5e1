//! The fuzzer's byte-level and text-aware mutations.
//!
//! The fuzzer's mutations: byte-level (flips, inserts, deletes, copies, splices) and
//! text-aware (numbers, field separators, quotes, line ends, whole lines) changes of valid
//! files, stacked a few at a time, all drawn from one seeded generator.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Bytes that mean something to one of the formats (CSV, JSON, TOML) or to a number.
const SPECIAL_BYTES: &[u8] = b",\n\r\"'=[]{}:.-+eE0123456789 \t#\\xNn\x00\xff";

/// Tokens that stress number and text parsers.
const SPECIAL_TOKENS: &[&str] = &[
    "NaN",
    "inf",
    "-inf",
    "1e309",
    "-0",
    "0",
    "1",
    "-1",
    "4294967296",
    "18446744073709551616",
    "99999999999999999999999999",
    "1e-320",
    "0.1",
    "\"\"",
    "\"a,b\"",
    "true",
    "null",
    "[]",
    "{}",
    "[[",
    "\u{fffd}",
    "\u{1F600}",
    "",
];

/// Most bytes an input grows to: larger ones are cut back.
const MAX_LEN: usize = 64 * 1024;

/// `seed` changed by 1 to 4 mutations; `corpus` gives material for splices.
pub fn mutate(seed: &[u8], corpus: &[Vec<u8>], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut data = seed.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        mutate_once(&mut data, corpus, rng);
    }
    data.truncate(MAX_LEN);
    data
}

fn mutate_once(data: &mut Vec<u8>, corpus: &[Vec<u8>], rng: &mut ChaCha8Rng) {
    let len = data.len();
    let at = |rng: &mut ChaCha8Rng| rng.random_range(0..=len);
    match rng.random_range(0..11) {
        0 if len > 0 => {
            let i = rng.random_range(0..len);
            data[i] ^= 1 << rng.random_range(0..8);
        }
        1 if len > 0 => {
            let i = rng.random_range(0..len);
            data[i] = SPECIAL_BYTES[rng.random_range(0..SPECIAL_BYTES.len())];
        }
        2 => {
            let byte = if rng.random_bool(0.5) {
                SPECIAL_BYTES[rng.random_range(0..SPECIAL_BYTES.len())]
            } else {
                rng.random()
            };
            data.insert(at(rng), byte);
        }
        3 if len > 0 => {
            let start = rng.random_range(0..len);
            let end = (start + rng.random_range(1..=16)).min(len);
            data.drain(start..end);
        }
        4 if len > 0 => {
            // Copy a range somewhere else (repeated fields, lines, tables).
            let start = rng.random_range(0..len);
            let end = (start + rng.random_range(1..=64)).min(len);
            let piece = data[start..end].to_vec();
            let to = at(rng);
            data.splice(to..to, piece);
        }
        5 => data.truncate(at(rng)),
        6 => replace_number(data, rng),
        7 => {
            let token = SPECIAL_TOKENS[rng.random_range(0..SPECIAL_TOKENS.len())];
            let to = at(rng);
            data.splice(to..to, token.bytes());
        }
        8 => edit_lines(data, rng),
        9 if !corpus.is_empty() => {
            // Splice: our head, another file's tail.
            let other = &corpus[rng.random_range(0..corpus.len())];
            let from = rng.random_range(0..=other.len());
            data.truncate(at(rng));
            data.extend_from_slice(&other[from..]);
        }
        _ => {
            let to = at(rng);
            data.splice(
                to..to,
                (0..rng.random_range(1..8)).map(|_| rng.random::<u8>()),
            );
        }
    }
}

/// Replaces one run of number characters with a special token or another number.
fn replace_number(data: &mut Vec<u8>, rng: &mut ChaCha8Rng) {
    let is_number = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e';
    let starts: Vec<usize> = (0..data.len())
        .filter(|&i| is_number(data[i]) && (i == 0 || !is_number(data[i - 1])))
        .collect();
    if starts.is_empty() {
        return;
    }
    let start = starts[rng.random_range(0..starts.len())];
    let end = (start..data.len())
        .find(|&i| !is_number(data[i]))
        .unwrap_or(data.len());
    let replacement = if rng.random_bool(0.5) {
        SPECIAL_TOKENS[rng.random_range(0..SPECIAL_TOKENS.len())].to_string()
    } else {
        let value: f64 = rng.random_range(-1e6..1e6);
        match rng.random_range(0..3) {
            0 => (value as i64).to_string(),
            1 => value.to_string(),
            _ => format!("{value:e}"),
        }
    };
    data.splice(start..end, replacement.bytes());
}

/// Drops, doubles or swaps whole lines.
fn edit_lines(data: &mut Vec<u8>, rng: &mut ChaCha8Rng) {
    let mut lines: Vec<Vec<u8>> = data.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let n = lines.len();
    let i = rng.random_range(0..n);
    match rng.random_range(0..3) {
        0 if n > 1 => {
            lines.remove(i);
        }
        1 => {
            let line = lines[i].clone();
            lines.insert(i, line);
        }
        _ => lines.swap(i, rng.random_range(0..n)),
    }
    *data = lines.join(&b'\n');
}
