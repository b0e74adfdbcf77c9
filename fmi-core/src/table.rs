//! A model's variable table as the running library holds it: the
//! [`ModelInfo`], its GUID and a dense index by value reference, all computed
//! once when the first instance is created and freed with the last one.
//!
//! Holding the table in reference-counted cells, rather than in a static that
//! lives until the library is unloaded, needs no platform finalizer (ELF
//! `.fini_array`, Mach-O `__mod_term_func`, Windows `DllMain`): importers such
//! as fmpy unload the library after every run, and nothing is left behind
//! once the last instance is freed.

use std::sync::{Arc, Mutex};

use crate::variables::{Causality, ModelInfo, ScalarType, ValueReference, Variable};

/// Where a value reference lives in the table, and what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot {
    /// Position (row) in the variable table.
    pub position: usize,
    /// The value reference of the row (of its first element).
    pub row: ValueReference,
    /// The element of an array row (0 for a scalar).
    pub element: usize,
    /// Its type.
    pub scalar_type: ScalarType,
    /// Its causality.
    pub causality: Causality,
}

/// A continuous state in the state vector, with its derivative.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateRow {
    /// The state's row.
    pub state: usize,
    /// Its derivative's row.
    pub derivative: usize,
    /// Where its values start in the state vector.
    pub offset: usize,
    /// How many values it has (its largest size).
    pub size: usize,
}

/// A model's identity and variable table, with what is derived from it.
#[derive(Debug)]
pub struct ModelTable {
    info: ModelInfo,
    guid: String,
    /// Per value reference (dense: value references are small integers).
    index: Vec<Option<Slot>>,
    /// Per value reference, its position in the state vector when it is a
    /// continuous state.
    state_at: Vec<Option<usize>>,
    /// Per value reference, the position of its state when it is a derivative.
    derivative_at: Vec<Option<usize>>,
    /// The continuous states, in the order of their derivatives.
    states: Vec<StateRow>,
    /// The number of values in the state vector.
    state_count: usize,
    /// Per element of the state vector, the value reference (the store's
    /// index) it is kept at.
    state_values: Vec<usize>,
    /// Whether every continuous state is a Float64 (the store's fast path).
    states_float64: bool,
}

impl ModelTable {
    /// Derives the GUID and the index from `info`.
    pub fn new(info: ModelInfo) -> Self {
        let size = info
            .variables
            .iter()
            .map(|v| v.value_reference as usize + v.size())
            .max()
            .unwrap_or(0);
        let row_of =
            |vr: ValueReference| info.variables.iter().position(|v| v.value_reference == vr);
        let mut states = Vec::new();
        let mut offset = 0;
        for (derivative, v) in info.variables.iter().enumerate() {
            if let Some(state) = v.derivative.and_then(row_of) {
                let size = info.variables[state].size();
                states.push(StateRow {
                    state,
                    derivative,
                    offset,
                    size,
                });
                offset += size;
            }
        }
        let mut index = vec![None; size];
        let mut state_at = vec![None; size];
        let mut derivative_at = vec![None; size];
        for (position, v) in info.variables.iter().enumerate() {
            let state = states
                .iter()
                .find(|s| s.state == position)
                .map(|s| s.offset);
            let derivative = states
                .iter()
                .find(|s| s.derivative == position)
                .map(|s| s.offset);
            for element in 0..v.size() {
                index[v.value_reference as usize + element] = Some(Slot {
                    position,
                    row: v.value_reference,
                    element,
                    scalar_type: v.scalar_type,
                    causality: v.causality,
                });
                state_at[v.value_reference as usize + element] = state.map(|o| o + element);
                derivative_at[v.value_reference as usize + element] =
                    derivative.map(|o| o + element);
            }
        }
        let mut state_values = vec![0; offset];
        for s in &states {
            let vr = info.variables[s.state].value_reference as usize;
            for k in 0..s.size {
                state_values[s.offset + k] = vr + k;
            }
        }
        let states_float64 = states
            .iter()
            .all(|s| info.variables[s.state].scalar_type == ScalarType::Float64);
        let guid = info.guid();
        ModelTable {
            state_values,
            states_float64,
            info,
            guid,
            index,
            state_at,
            derivative_at,
            states,
            state_count: offset,
        }
    }

    /// The continuous states, in the order of their derivatives.
    pub fn states(&self) -> &[StateRow] {
        &self.states
    }

    /// The number of values in the state vector (every state at its largest size).
    pub fn state_count(&self) -> usize {
        self.state_count
    }

    /// Per element of the state vector, the value reference it is kept at
    /// in the store.
    #[inline]
    pub fn state_values(&self) -> &[usize] {
        &self.state_values
    }

    /// Whether every continuous state is a Float64.
    #[inline]
    pub fn states_are_float64(&self) -> bool {
        self.states_float64
    }

    /// The nominal value of every continuous state as the model description
    /// declares it (1 where none is), in the state-vector layout.
    pub fn declared_nominals(&self, out: &mut [f64]) {
        for s in &self.states {
            let v = &self.info.variables[s.state];
            for k in 0..s.size {
                out[s.offset + k] = match v.nominal.len() {
                    0 => 1.0,
                    1 => v.nominal[0],
                    _ => v.nominal[k],
                };
            }
        }
    }

    /// Where row `position`'s values are in the state vector, when it is a state.
    pub fn state_of(&self, position: usize) -> Option<&StateRow> {
        self.states.iter().find(|s| s.state == position)
    }

    /// Where the state of derivative row `position` is, when it is a derivative.
    pub fn derivative_of(&self, position: usize) -> Option<&StateRow> {
        self.states.iter().find(|s| s.derivative == position)
    }

    /// Identity and variables.
    pub fn info(&self) -> &ModelInfo {
        &self.info
    }

    /// The content-derived GUID (see [`ModelInfo::guid`]).
    pub fn guid(&self) -> &str {
        &self.guid
    }

    /// One past the largest value reference.
    pub fn vr_count(&self) -> usize {
        self.index.len()
    }

    /// Where `vr` is in the table, with its type and causality.
    #[inline]
    pub fn slot(&self, vr: ValueReference) -> Option<Slot> {
        self.index.get(vr as usize).copied().flatten()
    }

    /// The position in the state vector of `vr`, when it is (an element of)
    /// a continuous state.
    #[inline]
    pub fn state_at(&self, vr: ValueReference) -> Option<usize> {
        self.state_at.get(vr as usize).copied().flatten()
    }

    /// The position in the state vector of the state whose derivative `vr` is.
    #[inline]
    pub fn derivative_at(&self, vr: ValueReference) -> Option<usize> {
        self.derivative_at.get(vr as usize).copied().flatten()
    }

    /// The variable with value reference `vr`.
    pub fn variable(&self, vr: ValueReference) -> Option<&Variable> {
        self.slot(vr).map(|s| &self.info.variables[s.position])
    }
}

/// The table of one model in a `static` of its crate: built when first
/// acquired, freed by [`TableCell::release_unused`] once nobody holds it.
pub struct TableCell {
    slot: Mutex<Option<Arc<ModelTable>>>,
}

impl TableCell {
    /// An empty cell, for a `static`.
    pub const fn new() -> Self {
        TableCell {
            slot: Mutex::new(None),
        }
    }

    /// The table, built from `build` unless it is held already.
    pub fn acquire(&self, build: impl FnOnce() -> ModelInfo) -> Arc<ModelTable> {
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(table) = slot.as_ref() {
            return Arc::clone(table);
        }
        let table = Arc::new(ModelTable::new(build()));
        *slot = Some(Arc::clone(&table));
        table
    }

    /// Frees the table when the cell holds the only reference (called after
    /// an instance, the last user of the table in a library, is freed).
    pub fn release_unused(&self) {
        let mut slot = self.slot.lock().unwrap_or_else(|e| e.into_inner());
        if slot.as_ref().is_some_and(|t| Arc::strong_count(t) == 1) {
            *slot = None;
        }
    }

    /// The address of this cell: a tag that tells the instances of different
    /// models (and of different loaded libraries) apart.
    pub fn tag(&'static self) -> usize {
        self as *const TableCell as usize
    }
}

impl Default for TableCell {
    fn default() -> Self {
        Self::new()
    }
}
