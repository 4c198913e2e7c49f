//! Invariant: a study is a built-in name or a TOML file `name`, `scenarios` (built-in
//! names or scenario files relative to the study file), `set` (overrides for every member,
//! before those of the command line); bad files, unknown members and members that would
//! share a directory are refused with a message naming the cause, never a panic.

use std::fs;
use std::path::PathBuf;

use quicksand_scenario::config::builtin;
use quicksand_scenario::config::render_commented;
use quicksand_scenario::study::{Study, StudyError};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qs-study-file-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn built_in_studies_resolve_with_overrides_on_every_member() {
    let s = Study::load("demo", &["grains.count=100".into()]).unwrap();
    assert_eq!(s.name, "demo");
    let names: Vec<&str> = s.members.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["demo-s100", "demo-s92", "demo-s82"]);
    assert!(s.members.iter().all(|m| m.grains.count == 100));
    assert_eq!(Study::load("paper", &[]).unwrap().members.len(), 3);
}

#[test]
fn a_study_file_lists_built_ins_and_relative_files_and_applies_its_sets_first() {
    let dir = tmp_dir("ok");
    fs::create_dir_all(dir.join("variants")).unwrap();
    let mut stiff = builtin::demo(0.82);
    stiff.name = "stiff-s82".into();
    stiff.contact.kn_n_m = 2e6;
    fs::write(dir.join("variants/stiff.toml"), render_commented(&stiff)).unwrap();
    let path = dir.join("mine.toml");
    fs::write(
        &path,
        r#"
name = "mine"
scenarios = ["demo-s100", "variants/stiff.toml"]
set = ["run.duration_s = 2.0", "grains.count = 300"]
"#,
    )
    .unwrap();
    let s = Study::load(path.to_str().unwrap(), &["grains.count=200".into()]).unwrap();
    assert_eq!(s.name, "mine");
    assert_eq!(s.members[0].name, "demo-s100");
    assert_eq!(s.members[1].name, "stiff-s82");
    assert_eq!(s.members[1].contact.kn_n_m, 2e6);
    assert_eq!(s.members[1].bubbles.target_saturation, 0.82);
    for m in &s.members {
        assert_eq!(m.run.duration_s, Some(2.0));
        assert_eq!(m.grains.count, 200, "the command line's --set comes last");
    }
    // Without `name`, the file's stem names the study.
    let anon = dir.join("anon.toml");
    fs::write(&anon, "scenarios = [\"demo-s92\"]\n").unwrap();
    assert_eq!(
        Study::load(anon.to_str().unwrap(), &[]).unwrap().name,
        "anon"
    );
}

#[test]
fn bad_studies_are_refused_with_the_cause() {
    let dir = tmp_dir("bad");
    let check = |text: &str, must: &[&str]| {
        let p = dir.join("s.toml");
        fs::write(&p, text).unwrap();
        let e = Study::load(p.to_str().unwrap(), &[])
            .unwrap_err()
            .to_string();
        for m in must {
            assert!(e.contains(m), "{text:?}: {e:?} lacks {m:?}");
        }
    };
    check("scenarios = []\n", &["empty"]);
    check("scenario = [\"demo-s100\"]\n", &["scenario"]);
    check("scenarios = [\"demo-s999\"]\n", &["demo-s999", "demo-s100"]);
    check(
        "scenarios = [\"demo-s100\"]\nset = [\"grains.cont = 3\"]\n",
        &["grains.cont", "grains.count"],
    );
    check(
        "scenarios = [\"demo-s100\", \"demo-s100\"]\n",
        &["demo-s100", "name"],
    );
    check("scenarios = [\"demo-s100\"\n", &["s.toml"]);
    assert!(matches!(
        Study::load("demo-s100", &[]),
        Err(StudyError::IsScenario(_))
    ));
    let e = Study::load("nosuch", &[]).unwrap_err().to_string();
    assert!(e.contains("demo") && e.contains("paper"), "{e}");
}
