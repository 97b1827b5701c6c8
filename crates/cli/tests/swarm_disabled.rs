//! Without the `swarm` feature, `ladybug swarm` and `ladybug robot` say how to build them.
#![cfg(not(feature = "swarm"))]

use std::process::Command;

#[test]
fn without_the_feature_the_commands_say_how_to_build_them() {
    for args in [
        &["swarm", "nonadaptive-basic"][..],
        &["robot", "nonadaptive-basic", "--index", "0"][..],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_ladybug"))
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--features swarm"), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}
