// scratch: not committed
use quicksand_lbm::bench::{run, LbmBenchInput};
use quicksand_lbm::{LatticeKind, Precision};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let aa = a[1] == "aa";
    let f32_ = a[2] == "f32";
    let sc = a[3] == "sc";
    let inp = LbmBenchInput {
        lattice: LatticeKind::D3Q15,
        precision: if f32_ { Precision::F32 } else { Precision::F64 },
        n: 100,
        steps: 40,
        shan_chen: sc,
        aa,
    };
    let r = run(&inp).unwrap();
    let j = r.to_json();
    println!(
        "{} {} {} mlups {:.1} bw {:.1}",
        a[1],
        a[2],
        a[3],
        j["metrics"]["mlups"].as_f64().unwrap(),
        j["metrics"]["bandwidth_gbs"].as_f64().unwrap()
    );
}
