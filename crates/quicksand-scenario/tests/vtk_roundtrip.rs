//! Invariants of the VTK writers: .vtp (grains) and .vti (fluid) files are well-formed XML
//! that an independent parser (quick-xml) reads back, each DataArray's byte-count header
//! matches its data, and every value survives (exactly for Float64 and integers, to f32
//! rounding for the fluid's Float32); the .pvd collection lists every snapshot by time,
//! replaces rather than duplicates, and a resumed one drops the entries after the resume time.

use std::collections::HashMap;
use std::fs;
use std::path::PathBuf;

use base64::Engine as _;
use quick_xml::events::Event;
use quick_xml::Reader;
use quicksand_scenario::output::{
    write_fluid_vti, write_grains_vtp, FluidFrame, GrainFrame, PvdCollection,
};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qs-vtk-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// A parsed DataArray: attributes and decoded bytes (without the UInt64 header).
struct Array {
    attrs: HashMap<String, String>,
    bytes: Vec<u8>,
}

/// Parses a VTK XML file with quick-xml: the root/element attributes by element name, and
/// the DataArrays by Name.
fn parse(
    path: &std::path::Path,
) -> (
    HashMap<String, HashMap<String, String>>,
    HashMap<String, Array>,
) {
    let text = fs::read_to_string(path).unwrap();
    let mut reader = Reader::from_str(&text);
    let mut elements = HashMap::new();
    let mut arrays = HashMap::new();
    let mut current: Option<HashMap<String, String>> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs: HashMap<String, String> = e
                    .attributes()
                    .map(|a| {
                        let a = a.unwrap();
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.unescape_value().unwrap().into_owned(),
                        )
                    })
                    .collect();
                if name == "DataArray" {
                    current = Some(attrs);
                } else {
                    elements.insert(name, attrs);
                }
            }
            Event::Text(t) => {
                if let Some(attrs) = current.take() {
                    let b64: String = t.unescape().unwrap().split_whitespace().collect();
                    let raw = base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .unwrap();
                    let n = u64::from_le_bytes(raw[..8].try_into().unwrap()) as usize;
                    assert_eq!(
                        n,
                        raw.len() - 8,
                        "byte-count header of {:?}",
                        attrs.get("Name")
                    );
                    let name = attrs["Name"].clone();
                    arrays.insert(
                        name,
                        Array {
                            attrs,
                            bytes: raw[8..].to_vec(),
                        },
                    );
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (elements, arrays)
}

fn f64s(a: &Array) -> Vec<f64> {
    assert_eq!(a.attrs["type"], "Float64");
    a.bytes
        .chunks(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}
fn f32s(a: &Array) -> Vec<f32> {
    assert_eq!(a.attrs["type"], "Float32");
    a.bytes
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn grains_vtp_parses_back_with_the_same_values() {
    let dir = tmp_dir("grains");
    let n = 7;
    let positions: Vec<[f64; 3]> = (0..n)
        .map(|i| [0.001 * i as f64, 1.0 / 3.0, -2.5e-3 * i as f64])
        .collect();
    let radius: Vec<f64> = (0..n).map(|i| 0.0024 + 1e-5 * i as f64).collect();
    let velocity: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, -0.1, 1e-300]).collect();
    let force: Vec<[f64; 3]> = (0..n).map(|i| [0.5, i as f64 * 1e3, -9.81]).collect();
    let contact_count: Vec<u32> = (0..n).map(|i| i as u32 % 5).collect();
    let id: Vec<u64> = (0..n).map(|i| 1000 + i as u64).collect();
    let frame = GrainFrame {
        positions: &positions,
        radius: &radius,
        velocity: &velocity,
        force: &force,
        contact_count: &contact_count,
        id: &id,
    };
    let path = dir.join("grains_000001.vtp");
    write_grains_vtp(&path, &frame).unwrap();
    let (el, arrays) = parse(&path);
    assert_eq!(el["VTKFile"]["type"], "PolyData");
    assert_eq!(el["VTKFile"]["header_type"], "UInt64");
    assert_eq!(el["Piece"]["NumberOfPoints"], n.to_string());
    let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<_>>();
    assert_eq!(f64s(&arrays["Points"]), flat(&positions));
    assert_eq!(arrays["Points"].attrs["NumberOfComponents"], "3");
    assert_eq!(f64s(&arrays["radius"]), radius);
    assert_eq!(f64s(&arrays["velocity"]), flat(&velocity));
    assert_eq!(f64s(&arrays["force"]), flat(&force));
    let cc: Vec<u32> = arrays["contact_count"]
        .bytes
        .chunks(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(cc, contact_count);
    let ids: Vec<u64> = arrays["id"]
        .bytes
        .chunks(8)
        .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(ids, id);
    let offsets: Vec<i64> = arrays["offsets"]
        .bytes
        .chunks(8)
        .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(offsets, (1..=n as i64).collect::<Vec<_>>());
    // A slice of the wrong length is an error, not a panic or a corrupt file.
    let bad = GrainFrame {
        radius: &radius[..3],
        ..frame
    };
    assert!(write_grains_vtp(&dir.join("bad.vtp"), &bad).is_err());
    assert!(!dir.join("bad.vtp").exists());
}

#[test]
fn fluid_vti_parses_back_with_the_same_values() {
    let dir = tmp_dir("fluid");
    let dims = [4usize, 3, 5];
    let n = dims.iter().product::<usize>();
    let density: Vec<f64> = (0..n).map(|i| 1000.0 + 0.1 * i as f64).collect();
    let pressure: Vec<f64> = (0..n).map(|i| 101325.0 - 7.5 * i as f64).collect();
    let velocity: Vec<[f64; 3]> = (0..n).map(|i| [1e-3 * i as f64, 0.0, -1.0 / 7.0]).collect();
    let phase: Vec<u8> = (0..n).map(|i| (i % 3 != 0) as u8).collect();
    let solid: Vec<u8> = (0..n).map(|i| (i % 4 == 0) as u8).collect();
    let frame = FluidFrame {
        dims,
        origin: [0.0, -0.025, 1e-3],
        spacing: [4.8e-4, 4.8e-4, 5e-4],
        density: &density,
        pressure: &pressure,
        velocity: &velocity,
        phase: &phase,
        solid: &solid,
        gas_density: None,
    };
    let path = dir.join("fluid_000001.vti");
    write_fluid_vti(&path, &frame).unwrap();
    let (el, arrays) = parse(&path);
    assert_eq!(el["VTKFile"]["type"], "ImageData");
    let image = &el["ImageData"];
    assert_eq!(image["WholeExtent"], "0 3 0 2 0 4");
    let nums = |s: &str| {
        s.split_whitespace()
            .map(|x| x.parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    };
    assert_eq!(nums(&image["Origin"]), frame.origin);
    assert_eq!(nums(&image["Spacing"]), frame.spacing);
    let as32 = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<_>>();
    assert_eq!(f32s(&arrays["density"]), as32(&density));
    assert_eq!(f32s(&arrays["pressure"]), as32(&pressure));
    let flat: Vec<f64> = velocity.iter().flatten().copied().collect();
    assert_eq!(f32s(&arrays["velocity"]), as32(&flat));
    assert_eq!(arrays["phase"].attrs["type"], "UInt8");
    assert_eq!(arrays["phase"].bytes, phase);
    assert_eq!(arrays["solid"].bytes, solid);
    assert!(!arrays.contains_key("gas_density"), "no gas, no gas array");
    // With a gas component its density is written too.
    let gas: Vec<f64> = (0..n).map(|i| 0.05 * i as f64).collect();
    let with_gas = FluidFrame {
        gas_density: Some(&gas),
        ..frame
    };
    write_fluid_vti(&path, &with_gas).unwrap();
    let (_, arrays) = parse(&path);
    assert_eq!(f32s(&arrays["gas_density"]), as32(&gas));
    let bad = FluidFrame {
        gas_density: Some(&gas[..n - 1]),
        ..frame
    };
    assert!(write_fluid_vti(&dir.join("bad.vti"), &bad).is_err());
    let bad = FluidFrame {
        dims: [4, 3, 4],
        ..frame
    };
    assert!(write_fluid_vti(&dir.join("bad.vti"), &bad).is_err());
}

#[test]
fn pvd_lists_snapshots_and_resumes() {
    let dir = tmp_dir("pvd");
    let path = dir.join("grains.pvd");
    let mut pvd = PvdCollection::new(&path);
    for k in 0..5 {
        pvd.add(0.25 * k as f64, &format!("grains_{k:06}.vtp"))
            .unwrap();
    }
    pvd.add(0.5, "grains_000002.vtp").unwrap();
    assert_eq!(
        pvd.entries().len(),
        5,
        "same time and file replaced, not duplicated"
    );
    let listed = |path: &std::path::Path| {
        let text = fs::read_to_string(path).unwrap();
        let mut reader = Reader::from_str(&text);
        let mut v = Vec::new();
        loop {
            match reader.read_event().unwrap() {
                Event::Empty(e) if e.name().as_ref() == b"DataSet" => {
                    let get = |k: &[u8]| {
                        e.try_get_attribute(k)
                            .unwrap()
                            .unwrap()
                            .unescape_value()
                            .unwrap()
                            .into_owned()
                    };
                    v.push((get(b"timestep").parse::<f64>().unwrap(), get(b"file")));
                }
                Event::Eof => break,
                _ => {}
            }
        }
        v
    };
    let v = listed(&path);
    assert_eq!(v.len(), 5);
    assert_eq!(v[3], (0.75, "grains_000003.vtp".to_string()));
    // Resume from t = 0.5: the later entries go, and the collection continues.
    let mut pvd = PvdCollection::resume(&path, 0.5).unwrap();
    assert_eq!(pvd.entries().len(), 3);
    pvd.add(0.6, "grains & co.vtp").unwrap();
    let v = listed(&path);
    assert_eq!(
        v.iter().map(|e| e.0).collect::<Vec<_>>(),
        [0.0, 0.25, 0.5, 0.6]
    );
    assert_eq!(v[3].1, "grains & co.vtp");
    assert_eq!(
        PvdCollection::resume(&path, 10.0).unwrap().entries(),
        pvd.entries()
    );
    assert!(!dir.join("grains.pvd.tmp").exists());
}
