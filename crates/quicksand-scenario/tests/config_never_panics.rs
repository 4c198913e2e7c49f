//! Invariant: loading a configuration returns a configuration or an error for every input
//! — random bytes, every truncation of a real file, byte flips, deleted and duplicated
//! lines, values replaced by other values of any type, random `--set` overrides — and
//! never panics; a configuration that loads also goes through the derived physical checks
//! (`derived::derive`, what `show --json` and a run do first) without panicking.

use quicksand_scenario::config::{builtin, derived, load_str, render_commented};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Loads `text` with `sets`; if it loads, derives. A panic anywhere fails the test.
fn try_load(text: &str, sets: &[String]) {
    if let Ok(cfg) = load_str(text, sets) {
        let _ = derived::derive(&cfg);
    }
}

/// Values of every TOML type and of awkward magnitudes.
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "3",
    "99999999999",
    "\"\"",
    "\"x\"",
    "\"d3q15\"",
    "true",
    "false",
    "[]",
    "[0]",
    "[1, 2, 3]",
    "[1e9, 1e9, 1e9]",
    "{}",
    "[\"a\"]",
    "1979-05-27",
];

#[test]
fn mutated_builtin_files_never_panic() {
    let mut rng = Pcg64::seed_from_u64(20261214);
    for (name, _) in builtin::SCENARIOS {
        let text = render_commented(&builtin::scenario(name).unwrap());
        let lines: Vec<&str> = text.lines().collect();
        // Every truncation at a line boundary, and a sample of byte positions.
        for k in 0..lines.len() {
            try_load(&lines[..k].join("\n"), &[]);
        }
        for _ in 0..50 {
            let mut cut = rng.gen_range(0..text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            try_load(&text[..cut], &[]);
        }
        for _ in 0..120 {
            let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            for _ in 0..rng.gen_range(1..4) {
                let i = rng.gen_range(0..l.len());
                match rng.gen_range(0..4) {
                    0 => {
                        l.remove(i);
                    }
                    1 => {
                        let d = l[i].clone();
                        l.insert(i, d);
                    }
                    2 => {
                        // Replace the value of a `key = value` line.
                        if let Some(eq) = l[i].find('=') {
                            let v = VALUES[rng.gen_range(0..VALUES.len())];
                            l[i] = format!("{}= {v}", &l[i][..eq]);
                        }
                    }
                    _ => {
                        // Flip one byte to a random ASCII character.
                        let mut b = l[i].clone().into_bytes();
                        if !b.is_empty() {
                            let j = rng.gen_range(0..b.len());
                            b[j] = rng.gen_range(0x20u8..0x7f);
                        }
                        l[i] = String::from_utf8_lossy(&b).into_owned();
                    }
                }
                if l.is_empty() {
                    break;
                }
            }
            try_load(&l.join("\n"), &[]);
        }
    }
}

#[test]
fn random_bytes_and_overrides_never_panic() {
    let mut rng = Pcg64::seed_from_u64(7);
    for _ in 0..2000 {
        let n = rng.gen_range(0..120);
        let b: Vec<u8> = (0..n).map(|_| rng.gen()).collect();
        try_load(&String::from_utf8_lossy(&b), &[]);
    }
    let base = render_commented(&builtin::scenario("demo-s100").unwrap());
    let keys: Vec<String> = base
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && l.contains('='))
        .map(|l| l[..l.find('=').unwrap()].trim().to_string())
        .collect();
    let sections: Vec<String> = base
        .lines()
        .filter(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').to_string())
        .collect();
    for _ in 0..1500 {
        let sec = &sections[rng.gen_range(0..sections.len())];
        let key = &keys[rng.gen_range(0..keys.len())];
        let v = VALUES[rng.gen_range(0..VALUES.len())];
        let set = match rng.gen_range(0..4) {
            0 => format!("{sec}.{key}={v}"),
            1 => format!("{key}={v}"),
            2 => format!("{sec}.{key}"),
            _ => format!("{sec}..{key}=={v}"),
        };
        try_load(&base, &[set]);
    }
}
