//! `run.mcap` (`vigil run --mcap`): the run as an MCAP recording for
//! Foxglove and ROS 2 tooling, written with the `mcap` crate in zstd
//! chunks, through a temporary file put in place with the run's other
//! outputs (none appears if the run stops).
//!
//! Channels, JSON-encoded, each with its JSON Schema (Foxglove's published
//! schemas, vendored in `schemas/` under their MIT licence; JSON rather
//! than protobuf: the schemas' text is the whole contract, any JSON reader
//! decodes the messages, and no protobuf toolchain is needed):
//!
//! | topic | schema | every | holds |
//! | --- | --- | --- | --- |
//! | `/tf` | `foxglove.FrameTransforms` | recorded step | `world` → `agent_{i}`, `target`, `estimate`, `vl1`, `vl2` |
//! | `/scene` | `foxglove.SceneUpdate` | recorded step with a change | obstacles, and the target's and leaders' balls (first); each agent's disc and footprint in its frame (first, and when its footprint's colour or its life changes); the estimate's ellipse |
//! | `/metrics` | `vigil.Metrics` | recorded step | coverage, errors, filter activity ([`messages::metrics`]) |
//! | `/events` | `foxglove.Log` | step with one | `[[event]]`s, contacts starting |
//!
//! Log and publish times are the simulation time in ns. A metadata record
//! `vigil` holds the world file's text, the seed, the plant and Vigil's
//! version. The same world and seed give the same bytes.

pub mod messages;

use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;

use super::atomic::{AtomicFile, Sealed};
use crate::sim::StepView;
use crate::surveillance::Sensor;
use crate::world::{Event, EventKind, Obstacle, Scenario};

/// Foxglove's schemas and Vigil's own, by name.
const SCHEMAS: [(&str, &str); 4] = [
    ("foxglove.FrameTransforms", include_str!("schemas/FrameTransforms.json")),
    ("foxglove.SceneUpdate", include_str!("schemas/SceneUpdate.json")),
    ("vigil.Metrics", include_str!("schemas/Metrics.json")),
    ("foxglove.Log", include_str!("schemas/Log.json")),
];
/// The topics, in [`SCHEMAS`]' order.
pub const TOPICS: [&str; 4] = ["/tf", "/scene", "/metrics", "/events"];

/// What the recording needs of the run beside its steps.
pub struct McapRun<'a> {
    /// The world file's text.
    pub world: &'a str,
    pub plant: &'a str,
}

/// The recording in the making (an observer of the run's recorded steps).
pub struct McapRecorder {
    writer: mcap::Writer<AtomicFile>,
    path: PathBuf,
    channels: [u16; 4],
    sequence: u32,
    radius: f64,
    sensor: Option<Sensor>,
    obstacles: Option<Vec<Obstacle>>,
    /// Each agent's look as last sent (its entity is re-sent on a change).
    looks: Vec<Option<messages::AgentLook>>,
    templates: messages::AgentTemplates,
    events: Vec<Event>,
    next_event: usize,
    buffer: Vec<u8>,
}

fn mcap_error(e: mcap::McapError) -> io::Error {
    io::Error::other(e.to_string())
}

impl McapRecorder {
    /// Starts `path` (a temporary file beside it) for `scenario`.
    pub fn create(path: &Path, scenario: &Scenario, run: &McapRun<'_>) -> io::Result<Self> {
        let file = AtomicFile::create(path)?;
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("vigil ", env!("CARGO_PKG_VERSION")))
            // One thread: the same bytes whatever the machine.
            .compression_threads(0)
            .compression_level(1)
            .create(file)
            .map_err(mcap_error)?;
        let mut channels = [0u16; 4];
        for (k, (name, schema)) in SCHEMAS.iter().enumerate() {
            let schema_id = writer.add_schema(name, "jsonschema", schema.as_bytes()).map_err(mcap_error)?;
            channels[k] = writer.add_channel(schema_id, TOPICS[k], "json", &BTreeMap::new()).map_err(mcap_error)?;
        }
        let metadata = BTreeMap::from([
            ("world".to_owned(), run.world.to_owned()),
            ("seed".to_owned(), scenario.seed.to_string()),
            ("plant".to_owned(), run.plant.to_owned()),
            ("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
        ]);
        writer.write_metadata(&mcap::records::Metadata { name: "vigil".to_owned(), metadata }).map_err(mcap_error)?;
        Ok(Self {
            writer,
            path: path.to_owned(),
            channels,
            sequence: 0,
            radius: scenario.agent.radius,
            sensor: scenario.agent.sensor,
            obstacles: Some(scenario.obstacles.clone()),
            looks: Vec::new(),
            templates: messages::AgentTemplates::default(),
            events: scenario.events.clone(),
            next_event: 0,
            buffer: Vec::with_capacity(1 << 16),
        })
    }

    fn write(&mut self, channel: usize, time: f64, message: &serde_json::Value) -> Result<(), String> {
        self.buffer.clear();
        serde_json::to_writer(&mut self.buffer, message).map_err(|e| e.to_string())?;
        self.write_buffer(channel, time)
    }

    /// Writes the message in the buffer.
    fn write_buffer(&mut self, channel: usize, time: f64) -> Result<(), String> {
        let t = messages::nanoseconds(time);
        let header =
            MessageHeader { channel_id: self.channels[channel], sequence: self.sequence, log_time: t, publish_time: t };
        self.sequence += 1;
        self.writer
            .write_to_known_channel(&header, &self.buffer)
            .map_err(|e| format!("cannot write the recording {}: {e}", self.path.display()))
    }

    /// Records a recorded step: `/tf`; on `/scene` what changed (the
    /// obstacles and the frames' shapes first, an agent whose look changed,
    /// the estimate's ellipse); `/metrics`.
    pub fn observe(&mut self, v: &StepView<'_>) -> Result<(), String> {
        self.buffer.clear();
        messages::frame_transforms(v, &mut self.buffer);
        self.write_buffer(0, v.time)?;
        let t = messages::stamp(v.time);
        let stamp = messages::stamp_text(v.time);
        let mut entities: Vec<String> = Vec::new();
        if let Some(obstacles) = self.obstacles.take() {
            if !obstacles.is_empty() {
                entities.push(messages::obstacle_entity(&t, &obstacles).to_string());
            }
            entities.extend(messages::frame_entities(&t, v.target.is_some()).iter().map(ToString::to_string));
        }
        self.looks.resize(v.x.len(), None);
        for i in 0..v.x.len() {
            let look = messages::AgentLook::of(v, i);
            if self.looks[i] != Some(look) {
                self.looks[i] = Some(look);
                let mut text = String::new();
                self.templates.write(&mut text, (i, look), &stamp, (self.radius, self.sensor.as_ref()));
                entities.push(text);
            }
        }
        entities.extend(messages::estimate_entity(v).map(|e| e.to_string()));
        if !entities.is_empty() {
            self.buffer.clear();
            self.buffer.extend_from_slice(messages::scene_update(&entities).as_bytes());
            self.write_buffer(1, v.time)?;
        }
        self.write(2, v.time, &messages::metrics(v))
    }

    /// Every step: the events and contacts of `/events`.
    pub fn every_step(&mut self, v: &StepView<'_>) -> Result<(), String> {
        while let Some(event) = self.events.get(self.next_event).filter(|e| e.at <= v.time + 1e-9) {
            let message = match event.kind {
                EventKind::AgentFail { agent } => format!("agent {agent} fails"),
                EventKind::SensorFail { agent } => format!("agent {agent}'s sensor fails"),
                EventKind::SensorRestore { agent } => format!("agent {agent}'s sensor is restored"),
                EventKind::AgentJoin { .. } => "an agent joins".to_owned(),
            };
            let warning = matches!(event.kind, EventKind::AgentFail { .. } | EventKind::SensorFail { .. });
            self.next_event += 1;
            self.write(3, v.time, &messages::log(v.time, warning, &message))?;
        }
        if v.contacts_started > 0 {
            let message =
                format!("{} contact{} started", v.contacts_started, if v.contacts_started == 1 { "" } else { "s" });
            self.write(3, v.time, &messages::log(v.time, true, &message))?;
        }
        Ok(())
    }

    /// Ends the recording (summary, indexes) and seals its file.
    pub fn finish(mut self) -> io::Result<Sealed> {
        self.writer.finish().map_err(mcap_error)?;
        self.writer.into_inner().seal()
    }
}
