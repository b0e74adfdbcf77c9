//! FMU state: a snapshot of everything an instance needs to continue
//! bit-identically (state-machine mode, times, the value store with its
//! event bookkeeping, the built model with its state), and its serialized
//! form.
//!
//! The state machine's mode is the FMI version's (a [`Mode`]); the rest is
//! the same for every version. Byte format, version 3, little-endian:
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
//! | 1 | whether the model asked to terminate |
//! | 1 + 8 | whether a next time event is defined, its time |
//! | 4 + 8 per value | the event indicators after the last event |
//! | 4 + per value | value count (one per value reference), then a tag (0 none, else 1 + the type's index in [`ScalarType::ALL`]) and its payload: 8 bytes for a number or Boolean, 4 + n bytes for a String or Binary |
//! | 1 + 4 + 8 per entry | whether a model is built, then its state vector ([`Model::export_state`]) |
//! | 4 | CRC-32 of all the bytes before |
//!
//! Deserializing checks the checksum, the version, the GUID and every field
//! against the variable table, then rebuilds the model from the stored
//! parameters (deterministically) and restores its state.

use std::fmt;

use std::path::PathBuf;
use std::sync::Arc;

use crate::interface::Interface;
use crate::model::{Context, Model, Values};
use crate::table::ModelTable;
use crate::variables::{ScalarType, Value};

/// The serialization format this layer writes and reads.
pub const FORMAT_VERSION: u32 = 3;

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
    /// The value store, with the time and the event bookkeeping.
    pub values: Values,
    /// The model, once built from the parameters.
    pub model: Option<M>,
    /// The experiment's start time.
    pub start_time: f64,
    /// The stop time, when one is defined.
    pub stop_time: Option<f64>,
    /// The end of the last successful step or integrator step.
    pub last_successful_time: f64,
    /// The model asked to end the simulation (Co-Simulation).
    pub terminated: bool,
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
            last_successful_time: self.last_successful_time,
            terminated: self.terminated,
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
        self.last_successful_time = source.last_successful_time;
        self.terminated = source.terminated;
    }
}

impl<M: Model, S: Mode> Snapshot<M, S> {
    /// The state right after instantiation: default values, no model, t = 0.
    pub fn initial(table: &Arc<ModelTable>, interface: Interface) -> Self {
        Snapshot {
            interface,
            state: S::INSTANTIATED,
            values: Values::defaults(table),
            model: None,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            terminated: false,
        }
    }

    /// The instance's time.
    #[inline]
    pub fn time(&self) -> f64 {
        self.values.time
    }

    /// What the model is built with: the experiment's start, the
    /// interface and the FMU's resources folder.
    pub fn context(&self, resources: Option<&PathBuf>) -> Context {
        Context {
            start_time: self.start_time,
            interface: self.interface,
            resources: resources.cloned(),
        }
    }

    /// Starts the experiment at `start` (checked by
    /// [`crate::experiment::check`]), with its stop time when defined.
    pub fn start_experiment(&mut self, start: f64, stop: Option<f64>) {
        self.start_time = start;
        self.stop_time = stop;
        self.values.time = start;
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
        for t in [self.start_time, self.values.time, self.last_successful_time] {
            b.extend_from_slice(&t.to_le_bytes());
        }
        b.push(u8::from(self.stop_time.is_some()));
        b.extend_from_slice(&self.stop_time.unwrap_or(0.0).to_le_bytes());
        b.push(u8::from(self.terminated));
        b.push(u8::from(self.values.next_event_time.is_some()));
        b.extend_from_slice(&self.values.next_event_time.unwrap_or(0.0).to_le_bytes());
        b.extend_from_slice(&(self.values.indicators.len() as u32).to_le_bytes());
        for z in &self.values.indicators {
            b.extend_from_slice(&z.to_le_bytes());
        }
        b.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for vr in 0..self.values.len() {
            write_value(&mut b, self.values.get(vr as u32).as_ref());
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
        table: &Arc<ModelTable>,
        bytes: &[u8],
        interface: Interface,
        resources: Option<&PathBuf>,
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
        let terminated = match r.u8()? {
            0 => false,
            1 => true,
            _ => return Err("invalid termination flag".into()),
        };
        let next_event_time = match (r.u8()?, r.f64()?) {
            (0, x) if x.to_bits() == 0 => None,
            (1, x) if x.is_finite() => Some(x),
            _ => return Err("invalid next event time".into()),
        };
        let mut values = Values::defaults(table);
        values.time = time;
        values.next_event_time = next_event_time;
        let nz = r.u32()? as usize;
        if nz != values.indicators.len() {
            return Err(format!(
                "{nz} event indicators for a model of {}",
                values.indicators.len()
            ));
        }
        for z in values.indicators.iter_mut() {
            *z = r.f64()?;
        }
        let count = r.u32()? as usize;
        if count != values.len() {
            return Err(format!(
                "{count} values for a table of {} value references",
                values.len()
            ));
        }
        for vr in 0..count as u32 {
            let value = read_value(&mut r)?;
            let expected = table.slot(vr).map(|s| s.scalar_type);
            match (value, expected) {
                (None, _) => values.clear(vr),
                (Some(v), Some(t)) if v.scalar_type() == t => values.store(vr, v),
                (Some(v), _) => {
                    let name = table
                        .slot(vr)
                        .map(|s| info.variables[s.position].element_name(s.element))
                        .unwrap_or_else(|| format!("value reference {vr}"));
                    return Err(format!(
                        "a {} value for {name}, which does not fit the variable table",
                        v.scalar_type().name()
                    ));
                }
            }
        }
        let has_model = r.u8()?;
        let len = r.u32()? as usize;
        let mut model_state = Vec::with_capacity(len.min(body.len() / 8));
        for _ in 0..len {
            model_state.push(r.f64()?);
        }
        if r.at != body.len() {
            let n = body.len() - r.at;
            let bytes = if n == 1 { "byte" } else { "bytes" };
            return Err(format!("{n} unexpected {bytes} after the state"));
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
                    None => {
                        let context = Context {
                            start_time,
                            interface,
                            resources: resources.cloned(),
                        };
                        M::build(&values, &context)
                            .map_err(|e| format!("the stored parameters do not build: {e}"))?
                    }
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
            last_successful_time,
            terminated,
        })
    }
}

/// The tag of a value: 0 none, else 1 + its type's index in [`ScalarType::ALL`].
fn tag(t: ScalarType) -> u8 {
    1 + ScalarType::ALL
        .iter()
        .position(|&u| u == t)
        .expect("every type is in ALL") as u8
}

fn write_value(b: &mut Vec<u8>, value: Option<&Value>) {
    let Some(value) = value else {
        b.push(0);
        return;
    };
    b.push(tag(value.scalar_type()));
    let bits: u64 = match *value {
        Value::Float64(x) => x.to_bits(),
        Value::Float32(x) => u64::from(x.to_bits()),
        Value::Int8(x) => x as i64 as u64,
        Value::UInt8(x) => u64::from(x),
        Value::Int16(x) => x as i64 as u64,
        Value::UInt16(x) => u64::from(x),
        Value::Int32(x) => x as i64 as u64,
        Value::UInt32(x) => u64::from(x),
        Value::Int64(x) => x as u64,
        Value::UInt64(x) => x,
        Value::Boolean(x) => u64::from(x),
        Value::String(ref s) => return write_bytes(b, s.as_bytes()),
        Value::Binary(ref bytes) => return write_bytes(b, bytes),
    };
    b.extend_from_slice(&bits.to_le_bytes());
}

fn write_bytes(b: &mut Vec<u8>, bytes: &[u8]) {
    b.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    b.extend_from_slice(bytes);
}

fn read_value(r: &mut Reader<'_>) -> Result<Option<Value>, String> {
    let tag = r.u8()?;
    if tag == 0 {
        return Ok(None);
    }
    let Some(&t) = ScalarType::ALL.get(usize::from(tag) - 1) else {
        return Err(format!("invalid value tag {tag}"));
    };
    let range = |what: &str| format!("a {what} value out of its range");
    Ok(Some(match t {
        ScalarType::String => {
            let n = r.u32()? as usize;
            let text = std::str::from_utf8(r.take(n)?).map_err(|_| "a String is not UTF-8")?;
            Value::String(text.to_owned())
        }
        ScalarType::Binary => {
            let n = r.u32()? as usize;
            Value::Binary(r.take(n)?.to_vec())
        }
        _ => {
            let bits = r.u64()?;
            let signed = bits as i64;
            match t {
                ScalarType::Float64 => Value::Float64(f64::from_bits(bits)),
                ScalarType::Float32 => Value::Float32(f32::from_bits(
                    u32::try_from(bits).map_err(|_| range("Float32"))?,
                )),
                ScalarType::Int8 => Value::Int8(i8::try_from(signed).map_err(|_| range("Int8"))?),
                ScalarType::UInt8 => Value::UInt8(u8::try_from(bits).map_err(|_| range("UInt8"))?),
                ScalarType::Int16 => {
                    Value::Int16(i16::try_from(signed).map_err(|_| range("Int16"))?)
                }
                ScalarType::UInt16 => {
                    Value::UInt16(u16::try_from(bits).map_err(|_| range("UInt16"))?)
                }
                ScalarType::Int32 => {
                    Value::Int32(i32::try_from(signed).map_err(|_| range("Int32"))?)
                }
                ScalarType::UInt32 => {
                    Value::UInt32(u32::try_from(bits).map_err(|_| range("UInt32"))?)
                }
                ScalarType::Int64 => Value::Int64(signed),
                ScalarType::UInt64 => Value::UInt64(bits),
                ScalarType::Boolean => match bits {
                    0 => Value::Boolean(false),
                    1 => Value::Boolean(true),
                    _ => return Err(range("Boolean")),
                },
                ScalarType::String | ScalarType::Binary => unreachable!("handled above"),
            }
        }
    }))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ModelInfo, Variable};

    crate::variables! {
        /// A first-order lag with a String parameter.
        enum Var {
            K => Variable::parameter("k", 2.0, "Gain"),
            Label => Variable::parameter("label", "lag", "A String"),
            X => Variable::output("x", "State").start(1.0),
            DerX => Variable::local("der(x)", "").derivative_of(Var::X.vr()),
        }
    }

    /// A model that keeps state of its own (its step count).
    #[derive(Clone)]
    struct Lag {
        steps: f64,
    }

    impl Model for Lag {
        crate::table_cell!();

        fn build_info() -> ModelInfo {
            ModelInfo::new("SnapshotLag", Var::rows())
        }

        fn build(values: &Values, _: &Context) -> Result<Self, String> {
            if values.real(Var::K.vr()) < 0.0 {
                return Err("k < 0".into());
            }
            Ok(Lag { steps: 0.0 })
        }

        fn export_state(&self) -> Vec<f64> {
            vec![self.steps]
        }

        fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
            match state {
                [steps] => {
                    self.steps = *steps;
                    Ok(())
                }
                _ => Err(format!("{} values for one", state.len())),
            }
        }
    }

    /// Two modes, the second only in Co-Simulation and only with a model.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum TestMode {
        Instantiated,
        Stepping,
    }

    impl fmt::Display for TestMode {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "{self:?}")
        }
    }

    impl Mode for TestMode {
        const MAGIC: &'static [u8; 8] = b"TESTSNAP";
        const INSTANTIATED: Self = TestMode::Instantiated;
        fn code(self) -> u8 {
            self as u8
        }
        fn from_code(code: u8) -> Option<Self> {
            [TestMode::Instantiated, TestMode::Stepping]
                .get(usize::from(code))
                .copied()
        }
        fn fits(self, interface: Interface) -> bool {
            self == TestMode::Instantiated || interface == Interface::CoSimulation
        }
        fn needs_model(self) -> bool {
            self == TestMode::Stepping
        }
    }

    type Snap = Snapshot<Lag, TestMode>;

    /// A snapshot in the middle of a run: model built, times, values set.
    fn running() -> (Arc<ModelTable>, Snap) {
        let table = Lag::table();
        let mut s = Snap::initial(&table, Interface::CoSimulation);
        s.state = TestMode::Stepping;
        s.start_experiment(0.5, Some(10.0));
        s.values.time = 1.25;
        s.values.store(Var::K.vr(), 3.0);
        s.values.store(Var::Label.vr(), "ünïcode");
        s.values.store(Var::X.vr(), -0.125);
        s.last_successful_time = 1.25;
        s.model = Some(Lag { steps: 7.0 });
        (table, s)
    }

    fn restore(table: &Arc<ModelTable>, bytes: &[u8]) -> Result<Snap, String> {
        Snap::deserialize(table, bytes, Interface::CoSimulation, None, None)
    }

    /// `bytes` with its checksum made right again after an edit.
    fn resealed(mut bytes: Vec<u8>) -> Vec<u8> {
        let n = bytes.len() - 4;
        let crc = crc32fast::hash(&bytes[..n]);
        bytes[n..].copy_from_slice(&crc.to_le_bytes());
        bytes
    }

    #[test]
    fn a_state_round_trips_to_the_same_bytes_and_values() {
        let (table, s) = running();
        let bytes = s.serialize(&table);
        let back = restore(&table, &bytes).expect("its own bytes");
        assert_eq!(back.serialize(&table), bytes);
        assert_eq!(back.state, TestMode::Stepping);
        assert_eq!(
            (back.start_time, back.time(), back.stop_time),
            (0.5, 1.25, Some(10.0))
        );
        assert_eq!(back.values.string(Var::Label.vr()), "ünïcode");
        assert_eq!(
            back.values.real(Var::X.vr()).to_bits(),
            (-0.125f64).to_bits()
        );
        assert_eq!(back.model.map(|m| m.steps), Some(7.0));
    }

    #[test]
    fn the_header_is_the_documented_layout() {
        // The module's table: magic, format version, GUID length and bytes,
        // interface, mode, then the times; the CRC-32 of the rest last.
        let (table, s) = running();
        let bytes = s.serialize(&table);
        let guid = table.guid();
        assert_eq!(&bytes[..8], b"TESTSNAP");
        assert_eq!(bytes[8..12], FORMAT_VERSION.to_le_bytes());
        assert_eq!(bytes[12..16], (guid.len() as u32).to_le_bytes());
        let at = 16 + guid.len();
        assert_eq!(&bytes[16..at], guid.as_bytes());
        assert_eq!(
            (bytes[at], bytes[at + 1]),
            (1, 1),
            "Co-Simulation, Stepping"
        );
        assert_eq!(bytes[at + 2..at + 10], 0.5f64.to_le_bytes());
        let n = bytes.len() - 4;
        assert_eq!(bytes[n..], crc32fast::hash(&bytes[..n]).to_le_bytes());
    }

    #[test]
    fn bad_bytes_are_refused_with_the_reason() {
        let (table, s) = running();
        let bytes = s.serialize(&table);
        let refused = |b: &[u8]| restore(&table, b).err().expect("refused");
        let e = refused(&bytes[..bytes.len() - 1]);
        assert!(e.starts_with("checksum mismatch"), "{e}");
        let mut flipped = bytes.clone();
        flipped[40] ^= 1;
        assert!(refused(&flipped).starts_with("checksum mismatch"));
        assert!(refused(b"FMI2SNAP\0\0\0\0\0\0\0\0")
            .starts_with("not a serialized FMU state of this layer"));
        assert!(refused(&[]).starts_with("not a serialized FMU state of this layer"));
        let mut version = bytes.clone();
        version[8] = 9;
        let e = refused(&resealed(version));
        assert_eq!(
            e,
            format!("format version 9; this FMU reads version {FORMAT_VERSION}")
        );
        let mut guid = bytes.clone();
        guid[16] ^= 0x01;
        assert!(refused(&resealed(guid)).starts_with("state of FMU "));
        let mut mode = bytes.clone();
        mode[17 + table.guid().len()] = 7;
        assert_eq!(refused(&resealed(mode)), "invalid state-machine mode");
        // Three bytes past the model's state, and room for the checksum.
        let mut extra = bytes[..bytes.len() - 4].to_vec();
        extra.extend_from_slice(&[0; 3 + 4]);
        assert_eq!(
            refused(&resealed(extra)),
            "3 unexpected bytes after the state"
        );
        let mut one = bytes[..bytes.len() - 4].to_vec();
        one.extend_from_slice(&[0; 1 + 4]);
        assert_eq!(refused(&resealed(one)), "1 unexpected byte after the state");
        let e = Snap::deserialize(&table, &bytes, Interface::ModelExchange, None, None)
            .err()
            .expect("refused");
        assert!(
            e.contains("cannot be restored into a Model Exchange instance"),
            "{e}"
        );
    }

    #[test]
    fn a_mode_that_needs_a_model_is_refused_without_one() {
        let (table, mut s) = running();
        s.model = None;
        let e = restore(&table, &s.serialize(&table))
            .err()
            .expect("refused");
        assert_eq!(e, "mode Stepping without a built model");
        // The stored parameters must build: k < 0 does not.
        let (table, mut s) = running();
        s.values.store(Var::K.vr(), -1.0);
        let e = restore(&table, &s.serialize(&table))
            .err()
            .expect("refused");
        assert_eq!(e, "the stored parameters do not build: k < 0");
    }
}
