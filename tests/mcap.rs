//! run.mcap (`vigil run --mcap`): the `mcap` crate's reader validates it
//! (summary, chunk indexes, chunk CRCs) and reads every message back, on
//! each channel its declared schema; one `/tf` and `/metrics` message per
//! recorded step; the same world and seed give the same bytes; a run
//! stopped by a signal leaves no run.mcap and no temporary file.

mod common;

use common::cli::{scratch, vigil};
use std::collections::HashMap;
use std::path::Path;
use std::process::Stdio;
use std::time::Duration;

fn world(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds").join(name).display().to_string()
}

fn recorded(dir: &Path, name: &str, extra: &[&str]) -> Vec<u8> {
    let mut args = vec!["run", "--quiet", "--mcap", "--out", dir.to_str().unwrap()];
    args.push(Box::leak(world(name).into_boxed_str()));
    args.extend_from_slice(extra);
    let out = vigil(&args);
    // (A shortened run may miss its world's [expect]: status 1, outputs written.)
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::read(dir.join("run.mcap")).unwrap()
}

#[test]
fn the_mcap_reader_validates_it_and_reads_every_message_on_its_schema() {
    let dir = scratch("mcap", "read");
    let bytes = recorded(&dir, "obstacles-safe.toml", &["--duration", "30"]);
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty());
    for index in &summary.chunk_indexes {
        assert_eq!(bytes[index.chunk_start_offset as usize], 0x06, "a chunk index points at a chunk record");
        assert_eq!(index.compression, "zstd");
    }
    let schema_of: HashMap<String, (String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().expect("a schema");
            (c.topic.clone(), (s.name.clone(), s.encoding.clone(), c.message_encoding.clone()))
        })
        .collect();
    let declared = [
        ("/tf", "foxglove.FrameTransforms"),
        ("/scene", "foxglove.SceneUpdate"),
        ("/metrics", "vigil.Metrics"),
        ("/events", "foxglove.Log"),
    ];
    for (topic, schema) in declared {
        assert_eq!(schema_of[topic], (schema.to_owned(), "jsonschema".to_owned(), "json".to_owned()), "{topic}");
    }
    let mut count: HashMap<String, u64> = HashMap::new();
    let options = mcap::read::Options::ValidateChunkCrcs.into();
    for message in mcap::MessageStream::new_with_options(&bytes, options).unwrap() {
        let message = message.unwrap();
        let decoded: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON");
        assert!(decoded.is_object());
        *count.entry(message.channel.topic.clone()).or_default() += 1;
    }
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count, count.values().sum::<u64>());
    // One /tf and /metrics per recorded step: trajectory.csv's times.
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut times: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    times.dedup();
    assert_eq!(count["/tf"], times.len() as u64);
    assert_eq!(count["/metrics"], times.len() as u64);
    assert!(count["/scene"] >= 1 && count.get("/events").copied().unwrap_or(0) == 0, "{count:?}");
    let metadata = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .filter_map(|r| match r.unwrap() {
            mcap::records::Record::Metadata(m) => Some(m),
            _ => None,
        })
        .next()
        .expect("a metadata record");
    assert_eq!(metadata.name, "vigil");
    assert_eq!(metadata.metadata["plant"], "physics");
    assert!(metadata.metadata["world"].contains("[safety]"), "the world file's text");
}

#[test]
fn contacts_and_events_are_logged() {
    let dir = scratch("mcap", "events");
    let bytes = recorded(&dir, "ring-fault-hold.toml", &["--duration", "70", "--plant", "kinematic"]);
    let logs: Vec<String> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/events")
        .map(|m| serde_json::from_slice::<serde_json::Value>(&m.data).unwrap()["message"].as_str().unwrap().to_owned())
        .collect();
    assert!(logs.iter().any(|l| l == "agent 2 fails"), "{logs:?}");
}

#[test]
fn the_same_world_and_seed_give_the_same_bytes() {
    let (a, b) = (scratch("mcap", "same-a"), scratch("mcap", "same-b"));
    let first = recorded(&a, "ring-paper-tracked.toml", &["--duration", "20"]);
    assert_eq!(first, recorded(&b, "ring-paper-tracked.toml", &["--duration", "20"]));
    assert_ne!(first, recorded(&b, "ring-paper-tracked.toml", &["--duration", "20", "--seed", "7"]));
}

#[test]
fn a_stopped_run_leaves_no_recording() {
    let dir = scratch("mcap", "killed");
    for (signal, wait) in [("TERM", 400), ("INT", 900)] {
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_vigil"))
            .args([
                "run",
                "--quiet",
                "--mcap",
                "--duration",
                "200",
                "--out",
                dir.to_str().unwrap(),
                &world("swarm-1000.toml"),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(wait));
        assert!(
            std::process::Command::new("kill")
                .arg(format!("-{signal}"))
                .arg(child.id().to_string())
                .status()
                .unwrap()
                .success()
        );
        let out = child.wait_with_output().unwrap();
        assert!(!out.status.success());
        let left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n != ".vigil.lock")
            .collect();
        assert!(left.is_empty(), "SIG{signal} left {left:?}");
    }
}

#[test]
fn a_world_can_ask_for_its_recording() {
    let dir = scratch("mcap", "output");
    let text = std::fs::read_to_string(world("hexagon.toml")).unwrap() + "\n[output]\nmcap = true\n";
    std::fs::write(dir.join("hexagon.toml"), text.as_bytes()).unwrap();
    let out = dir.join("out");
    let run = vigil(&[
        "run",
        "--quiet",
        "--duration",
        "2",
        dir.join("hexagon.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(matches!(run.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(mcap::Summary::read(&std::fs::read(out.join("run.mcap")).unwrap()).unwrap().is_some());
    std::fs::write(dir.join("bad.toml"), text.replace("mcap = true", "mcap = \"yes\"")).unwrap();
    let bad = vigil(&["check", dir.join("bad.toml").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("bad.toml:") && stderr.contains("output.mcap"), "{stderr}");
}
