//! FMU state: a snapshot of everything an instance needs to continue
//! bit-identically (state-machine mode, times, parameter and input values,
//! the built model with its state), and its serialized form.
//!
//! The state machine's mode is the FMI version's (a [`Mode`]); the rest is
//! the same for every version. Byte format, version 2, little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic of the FMI version ([`Mode::MAGIC`]: `FMI2SNAP`, `FMI3SNAP`) |
//! | 4 | format version |
//! | 4 + n | GUID length and UTF-8 bytes |
//! | 1 | interface (0 Model Exchange, 1 Co-Simulation) |
//! | 1 | state-machine mode |
//! | 3 × 8 | start time, time, last successful time |
//! | 1 + 8 | whether a stop time is defined, the stop time |
//! | 4 + 9 per value | value count (one per table row), then a tag (0 none, 1 Real, 2 Integer, 3 Boolean) and 8 payload bytes |
//! | 1 + 4 + 8 per entry | whether a model is built, then its state vector ([`Model::export_state`]) |
//! | 4 | CRC-32 of all the bytes before |
//!
//! Deserializing checks the checksum, the version, the GUID and every field
//! against the variable table, then rebuilds the model from the stored
//! parameters (deterministically) and restores its state.

use std::fmt;

use crate::interface::Interface;
use crate::model::{Model, Values};
use crate::table::ModelTable;
use crate::variables::{Causality, ScalarType, Value};

/// The serialization format this layer writes and reads.
pub const FORMAT_VERSION: u32 = 2;

/// A state-machine mode of one FMI version, as a snapshot stores it.
pub trait Mode: Copy + Eq + fmt::Display + 'static {
    /// The magic bytes that open a serialized FMU state of this version.
    const MAGIC: &'static [u8; 8];
    /// The mode right after instantiation.
    const INSTANTIATED: Self;
    /// Its byte in the serialized form.
    fn code(self) -> u8;
    /// The mode of a byte, if any.
    fn from_code(code: u8) -> Option<Self>;
    /// Whether an instance of `interface` can be in this mode.
    fn fits(self, interface: Interface) -> bool;
    /// Whether the mode needs a built model (the run has started).
    fn needs_model(self) -> bool;
}

/// A copy of an instance's state. The fields are the instance's own: the
/// version layers read and write them directly.
pub struct Snapshot<M: Model, S: Mode> {
    /// The interface of the instance.
    pub interface: Interface,
    /// The state-machine mode.
    pub state: S,
    /// Every parameter and input value.
    pub values: Values,
    /// The model, once built from the parameters.
    pub model: Option<M>,
    /// The experiment's start time.
    pub start_time: f64,
    /// The stop time, when one is defined.
    pub stop_time: Option<f64>,
    /// The instance's time.
    pub time: f64,
    /// The end of the last successful step or integrator step.
    pub last_successful_time: f64,
}

impl<M: Model, S: Mode> Clone for Snapshot<M, S> {
    fn clone(&self) -> Self {
        Snapshot {
            interface: self.interface,
            state: self.state,
            values: self.values.clone(),
            model: self.model.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            last_successful_time: self.last_successful_time,
        }
    }

    /// Field by field, so that the model and the values reuse their buffers.
    fn clone_from(&mut self, source: &Self) {
        self.interface = source.interface;
        self.state = source.state;
        self.values.clone_from(&source.values);
        match (&mut self.model, &source.model) {
            (Some(target), Some(model)) => target.clone_from(model),
            (target, model) => *target = model.clone(),
        }
        self.start_time = source.start_time;
        self.stop_time = source.stop_time;
        self.time = source.time;
        self.last_successful_time = source.last_successful_time;
    }
}

impl<M: Model, S: Mode> Snapshot<M, S> {
    /// The state right after instantiation: default values, no model, t = 0.
    pub fn initial(table: &ModelTable, interface: Interface) -> Self {
        Snapshot {
            interface,
            state: S::INSTANTIATED,
            values: Values::defaults(table),
            model: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
        }
    }

    /// Starts the experiment at `start` (checked by
    /// [`crate::experiment::check`]), with its stop time when defined.
    pub fn start_experiment(&mut self, start: f64, stop: Option<f64>) {
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.last_successful_time = start;
    }

    /// The serialized bytes, for the model of `table`.
    pub fn serialize(&self, table: &ModelTable) -> Vec<u8> {
        let guid = table.guid();
        let mut b = Vec::with_capacity(256);
        b.extend_from_slice(S::MAGIC);
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        b.extend_from_slice(guid.as_bytes());
        b.push(self.interface as u8);
        b.push(self.state.code());
        for t in [self.start_time, self.time, self.last_successful_time] {
            b.extend_from_slice(&t.to_le_bytes());
        }
        b.push(u8::from(self.stop_time.is_some()));
        b.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        let variables = &table.info().variables;
        b.extend_from_slice(&(variables.len() as u32).to_le_bytes());
        for var in variables {
            let (tag, payload) = match self.values.get(var.value_reference) {
                None => (0u8, 0u64),
                Some(Value::Real(x)) => (1, x.to_bits()),
                Some(Value::Integer(x)) => (2, i64::from(x) as u64),
                Some(Value::Boolean(x)) => (3, u64::from(x)),
            };
            b.push(tag);
            b.extend_from_slice(&payload.to_le_bytes());
        }
        match &self.model {
            None => {
                b.push(0);
                b.extend_from_slice(&0u32.to_le_bytes());
            }
            Some(m) => {
                let state = m.export_state();
                b.push(1);
                b.extend_from_slice(&(state.len() as u32).to_le_bytes());
                for x in state {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        let crc = crc32fast::hash(&b);
        b.extend_from_slice(&crc.to_le_bytes());
        b
    }

    /// Parses and checks serialized bytes; the error says what was wrong.
    ///
    /// The model is rebuilt from the stored parameters, or, when `like` (the
    /// restoring instance's own state) holds a model built from the same
    /// parameters, cloned from it: building is deterministic, so both give
    /// the same model, and the clone costs a copy.
    pub fn deserialize(
        table: &ModelTable,
        bytes: &[u8],
        interface: Interface,
        like: Option<&Snapshot<M, S>>,
    ) -> Result<Self, String> {
        let info = table.info();
        let magic = S::MAGIC;
        if bytes.len() < magic.len() + 8 || &bytes[..magic.len()] != magic {
            return Err(format!(
                "not a serialized FMU state of this layer ({} bytes, no {} header)",
                bytes.len(),
                String::from_utf8_lossy(magic)
            ));
        }
        let (body, crc) = bytes.split_at(bytes.len() - 4);
        let crc = u32::from_le_bytes(crc.try_into().map_err(|_| "truncated")?);
        if crc32fast::hash(body) != crc {
            return Err(format!(
                "checksum mismatch: the {} bytes are truncated or corrupt",
                bytes.len()
            ));
        }
        let mut r = Reader {
            bytes: body,
            at: magic.len(),
        };
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "format version {version}; this FMU reads version {FORMAT_VERSION}"
            ));
        }
        let guid_len = r.u32()? as usize;
        let guid =
            String::from_utf8(r.take(guid_len)?.to_vec()).map_err(|_| "GUID is not UTF-8")?;
        let expected = table.guid();
        if guid != expected {
            return Err(format!("state of FMU {guid}, not of this FMU {expected}"));
        }
        let stored = Interface::from_raw(i32::from(r.u8()?)).ok_or("invalid interface")?;
        if stored != interface {
            return Err(format!(
                "a state of a {} instance cannot be restored into a {} instance",
                stored.name(),
                interface.name()
            ));
        }
        let state = S::from_code(r.u8()?).ok_or("invalid state-machine mode")?;
        if !state.fits(interface) {
            return Err(format!("mode {state} is not a {} mode", interface.name()));
        }
        let start_time = r.f64()?;
        let time = r.f64()?;
        let last_successful_time = r.f64()?;
        if ![start_time, time, last_successful_time]
            .iter()
            .all(|t| t.is_finite())
        {
            return Err("times are not finite".into());
        }
        let stop_time = match (r.u8()?, r.f64()?) {
            (0, x) if x.to_bits() == 0 => None,
            (1, x) if x.is_finite() => Some(x),
            _ => return Err("invalid stop time".into()),
        };
        let count = r.u32()? as usize;
        if count != info.variables.len() {
            return Err(format!(
                "{count} values for a table of {}",
                info.variables.len()
            ));
        }
        let mut values = Values::defaults(table);
        for var in &info.variables {
            let tag = r.u8()?;
            let payload = r.u64()?;
            let stored = matches!(var.causality, Causality::Parameter | Causality::Input);
            let value = match (tag, var.scalar_type, stored) {
                (0, _, false) => None,
                (1, ScalarType::Real, true) => Some(Value::Real(f64::from_bits(payload))),
                (2, ScalarType::Integer, true) => Some(Value::Integer(
                    i32::try_from(payload as i64)
                        .map_err(|_| format!("{}: Integer out of range", var.name))?,
                )),
                (3, ScalarType::Boolean, true) if payload <= 1 => {
                    Some(Value::Boolean(payload == 1))
                }
                _ => {
                    return Err(format!(
                        "value of {} does not fit the variable table",
                        var.name
                    ))
                }
            };
            if let Some(v) = value {
                values.store(var.value_reference, v);
            }
        }
        let has_model = r.u8()?;
        let len = r.u32()? as usize;
        let mut model_state = Vec::with_capacity(len.min(body.len() / 8));
        for _ in 0..len {
            model_state.push(r.f64()?);
        }
        if r.at != body.len() {
            return Err(format!(
                "{} unexpected bytes after the state",
                body.len() - r.at
            ));
        }
        let model = match has_model {
            0 if len == 0 => None,
            1 => {
                let built = like.and_then(|l| {
                    l.model
                        .as_ref()
                        .filter(|_| l.values.same_parameters(&values, table))
                });
                let mut m = match built {
                    Some(m) => m.clone(),
                    None => M::build(&values, start_time, interface)
                        .map_err(|e| format!("the stored parameters do not build: {e}"))?,
                };
                m.import_state(&model_state)?;
                Some(m)
            }
            _ => return Err("invalid model flag".into()),
        };
        let needs_model = state.needs_model();
        if needs_model && model.is_none() {
            return Err(format!("mode {state} without a built model"));
        }
        Ok(Snapshot {
            interface,
            state,
            values,
            model,
            start_time,
            stop_time,
            time,
            last_successful_time,
        })
    }
}

/// Bounds-checked little-endian reads.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let Some(end) = end else {
            return Err(format!(
                "truncated: {n} more bytes needed at offset {}",
                self.at
            ));
        };
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }

    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
}
