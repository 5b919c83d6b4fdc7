//! Help → Licences lists every crate compiled into the `vena` binary: checked against `cargo tree`.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use vena_app::licences::{CRATES, PROBLEM, TEXTS};

#[test]
fn every_crate_in_the_binary_has_its_licence() {
    assert_eq!(PROBLEM, None, "the build script could not make the list");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let out = Command::new(cargo)
        .args([
            "tree",
            "--locked",
            "--offline",
            "-e",
            "normal",
            "--prefix",
            "none",
            "--format",
            "{p}",
            "-p",
            "vena",
            "--manifest-path",
        ])
        .arg(root.join("Cargo.toml"))
        .output()
        .expect("run cargo tree");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let linked: BTreeSet<(String, String)> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let mut parts = l.split_whitespace();
            let name = parts.next()?.to_owned();
            let version = parts.next()?.trim_start_matches('v').to_owned();
            Some((name, version))
        })
        .collect();
    assert!(linked.len() > 100, "cargo tree listed only {} crates", linked.len());
    let listed: BTreeSet<(String, String)> = CRATES.iter().map(|c| (c.name.to_owned(), c.version.to_owned())).collect();
    let missing: Vec<_> = linked.difference(&listed).collect();
    assert!(missing.is_empty(), "crates in the binary without a licence entry: {missing:?}");
    for c in CRATES {
        assert!(!c.license.is_empty(), "{} has no licence expression", c.name);
        for (_, i) in c.texts {
            assert!(*i < TEXTS.len());
        }
    }
    let with_text = CRATES.iter().filter(|c| !c.texts.is_empty()).count();
    assert!(with_text * 10 > CRATES.len() * 8, "only {with_text} of {} crates have licence text", CRATES.len());
    let vena = CRATES.iter().find(|c| c.name == "vena").expect("Vena itself is listed");
    assert!(!vena.texts.is_empty(), "Vena's own licence files are included");
}
