//! Invariants of the streaming CSV series: a row pushed is on disk at once (a crash loses
//! nothing already written, and a torn last line is dropped by the reader, not fatal);
//! resuming keeps the header and the rows up to the resume time, cuts the later ones and
//! continues without duplicates or gaps — by time, or by the row count a checkpoint
//! recorded, refusing a file that lost rows from before the checkpoint; values round-trip
//! exactly; a header that does not match the run is refused.

use std::fs;
use std::io::Write;
use std::path::PathBuf;

use quicksand_scenario::output::series::{column_depth, header_line, names};
use quicksand_scenario::output::{
    probe_column, Column, OutputError, Quantity, Series, SeriesWriter,
};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qs-series-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn cols() -> Vec<Column> {
    Quantity::Ru.columns(&[0.6, 2.7, 4.8])
}

#[test]
fn names_and_header_follow_the_spec() {
    assert_eq!(probe_column(names::RU, 0.6), "ru_0.60m");
    assert_eq!(column_depth("cn_mech_2.70m", names::CN_MECH), Some(2.7));
    assert_eq!(column_depth("cn_mech_2.70m", names::CN), None);
    assert_eq!(
        header_line(&Quantity::PorePressure.columns(&[0.6, 2.7])),
        "time_s,ue_0.60m [kPa],ue_2.70m [kPa]"
    );
    assert_eq!(
        header_line(&Quantity::Saturation.columns(&[0.6])),
        "time_s,S_0.60m [-],S_total [-]"
    );
    assert_eq!(
        header_line(&Quantity::Coordination.columns(&[4.8])),
        "time_s,cn_4.80m [-],cn_mech_4.80m [-]"
    );
    assert_eq!(
        header_line(&Quantity::Health.columns(&[])),
        "time_s,mass_drift [-],mach_max [-],kinetic_energy_j [J],lbm_steps_per_s [1/s]"
    );
    assert_eq!(
        header_line(&Quantity::Motion.columns(&[])),
        "time_s,accel_g [g],velocity_m_s [m/s]"
    );
    let run = PathBuf::from("run");
    assert_eq!(
        Quantity::ShearStrain.path(&run),
        run.join("series/shear_strain.csv")
    );
}

#[test]
fn values_round_trip_exactly() {
    let dir = tmp_dir("roundtrip");
    let path = Quantity::Ru.path(&dir);
    let specials = [
        0.1,
        -1.0 / 3.0,
        1e-300,
        -2.5e300,
        f64::MIN_POSITIVE,
        123456789.12345679,
        0.0,
        -0.0,
        7e-6,
        f64::NAN,
        f64::INFINITY,
    ];
    let mut w = SeriesWriter::create(&path, &cols()).unwrap();
    let mut rows = Vec::new();
    for (k, &x) in specials.iter().enumerate() {
        let t = 0.0048 * k as f64 + 1e-9;
        let row = [x, x * 0.7, (k as f64).sqrt()];
        w.push(t, &row).unwrap();
        rows.push((t, row));
    }
    let s = Series::read(&path).unwrap();
    assert!(!s.dropped_partial_line);
    assert_eq!(s.columns, cols());
    assert_eq!(s.len(), rows.len());
    for (r, (t, row)) in rows.iter().enumerate() {
        assert_eq!(s.time_s[r].to_bits(), t.to_bits());
        for c in 0..3 {
            let (a, b) = (s.values[c][r], row[c]);
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{a} vs {b}"
            );
        }
    }
    assert_eq!(
        s.probe_columns(names::RU)
            .iter()
            .map(|p| p.0)
            .collect::<Vec<_>>(),
        [0.6, 2.7, 4.8]
    );
}

#[test]
fn a_crash_mid_row_loses_only_the_torn_row() {
    let dir = tmp_dir("crash");
    let path = Quantity::Ru.path(&dir);
    {
        let mut w = SeriesWriter::create(&path, &cols()).unwrap();
        for k in 0..5 {
            w.push(k as f64 * 0.5, &[k as f64, 1.0, 2.0]).unwrap();
        }
        // The writer is not dropped cleanly: leak it, as a killed process would.
        std::mem::forget(w);
    }
    // Every pushed row is already in the file, without any flush or close.
    assert_eq!(Series::read(&path).unwrap().len(), 5);
    // A crash in the middle of the next row leaves a torn line.
    fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap()
        .write_all(b"2.5,5.0,1.2")
        .unwrap();
    let s = Series::read(&path).unwrap();
    assert!(s.dropped_partial_line);
    assert_eq!(s.len(), 5);
    assert_eq!(s.time_s.last(), Some(&2.0));
    // A torn number that still parses is dropped too: only the newline marks a whole row.
    fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap()
        .write_all(b"2")
        .unwrap();
    assert_eq!(Series::read(&path).unwrap().len(), 5);
    // A defect before the last line is an error naming that line.
    let text = fs::read_to_string(&path)
        .unwrap()
        .replacen("1,1,2", "1,x,2", 1);
    let err = Series::parse(&path, &text).unwrap_err();
    assert!(matches!(err, OutputError::Format { line: 3, .. }), "{err}");
}

#[test]
fn resume_cuts_rows_after_the_resume_time_and_keeps_the_header() {
    let dir = tmp_dir("resume");
    let path = Quantity::Ru.path(&dir);
    let mut w = SeriesWriter::create(&path, &cols()).unwrap();
    for k in 0..10 {
        w.push(k as f64 * 0.1, &[k as f64, 0.0, 0.0]).unwrap();
    }
    drop(w);
    fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap()
        .write_all(b"1.0,10")
        .unwrap();
    // Checkpoint at t = 0.5 (row 5): rows 6..9 and the torn line go; the run continues.
    let mut w = SeriesWriter::resume(&path, &cols(), 0.5).unwrap();
    assert_eq!(w.last_time(), Some(0.5));
    assert!(
        w.push(0.5, &[5.0, 0.0, 0.0]).is_err(),
        "a duplicate time is refused"
    );
    for k in 6..12 {
        w.push(k as f64 * 0.1, &[k as f64, 0.0, 0.0]).unwrap();
    }
    let s = Series::read(&path).unwrap();
    assert!(!s.dropped_partial_line);
    assert_eq!(s.columns, cols());
    let expected: Vec<f64> = (0..12).map(|k| k as f64).collect();
    assert_eq!(s.values[0], expected, "no duplicates, no gaps");
    assert_eq!(
        fs::read_to_string(&path).unwrap().matches("time_s").count(),
        1
    );
    // Resuming a file that does not exist yet creates it.
    let other = Quantity::Settlement.path(&dir);
    let mut w = SeriesWriter::resume(&other, &Quantity::Settlement.columns(&[]), 3.0).unwrap();
    w.push(3.1, &[0.01]).unwrap();
    assert_eq!(Series::read(&other).unwrap().len(), 1);
}

#[test]
fn resume_by_row_count_cuts_after_the_checkpoint_and_refuses_a_gap() {
    let dir = tmp_dir("resume-rows");
    let path = Quantity::Ru.path(&dir);
    let mut w = SeriesWriter::create(&path, &cols()).unwrap();
    for k in 0..6 {
        w.push(k as f64 * 0.1, &[k as f64, 0.0, 0.0]).unwrap();
    }
    drop(w);
    fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap()
        .write_all(b"0.6,6,0")
        .unwrap();
    let mut w = SeriesWriter::resume_rows(&path, &cols(), 4).unwrap();
    assert_eq!(
        w.last_time(),
        Some(3.0 * 0.1),
        "the 4th row's time, exactly"
    );
    assert!(w.push(0.3, &[3.0, 0.0, 0.0]).is_err(), "no duplicate row");
    for k in 4..8 {
        w.push(k as f64 * 0.1, &[k as f64, 0.0, 0.0]).unwrap();
    }
    let s = Series::read(&path).unwrap();
    assert!(!s.dropped_partial_line);
    assert_eq!(s.values[0], (0..8).map(|k| k as f64).collect::<Vec<_>>());
    // A checkpoint that counted more rows than the file holds: output was lost.
    let err = SeriesWriter::resume_rows(&path, &cols(), 9).unwrap_err();
    assert!(
        err.to_string().contains("holds 8 complete rows") && err.to_string().contains("gap"),
        "{err}"
    );
    assert_eq!(
        Series::read(&path).unwrap().len(),
        8,
        "a refusal cuts nothing"
    );
    // No file and no rows: a fresh series; no file but rows expected: refused.
    let other = Quantity::Settlement.path(&dir);
    let sc = Quantity::Settlement.columns(&[]);
    assert!(SeriesWriter::resume_rows(&other, &sc, 2).is_err());
    SeriesWriter::resume_rows(&other, &sc, 0).unwrap();
    assert_eq!(Series::read(&other).unwrap().len(), 0);
}

#[test]
fn resume_refuses_a_different_header() {
    let dir = tmp_dir("header");
    let path = Quantity::Ru.path(&dir);
    SeriesWriter::create(&path, &cols()).unwrap();
    let other = Quantity::Ru.columns(&[0.6, 2.7]);
    let err = SeriesWriter::resume(&path, &other, 0.0).unwrap_err();
    assert!(matches!(err, OutputError::HeaderMismatch { .. }), "{err}");
}

#[test]
fn bad_rows_and_names_are_errors_not_panics() {
    let dir = tmp_dir("bad");
    let path = Quantity::Ru.path(&dir);
    let mut w = SeriesWriter::create(&path, &cols()).unwrap();
    assert!(w.push(0.0, &[1.0]).is_err());
    assert!(w.push(f64::NAN, &[1.0, 2.0, 3.0]).is_err());
    let bad = [Column::new("a,b", "kPa")];
    assert!(SeriesWriter::create(&dir.join("bad.csv"), &bad).is_err());
    assert!(Series::parse(&path, "").is_err());
    assert!(Series::parse(&path, "t,x [m]\n").is_err());
}
