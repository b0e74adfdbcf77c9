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
    /// Position in the variable table.
    pub position: usize,
    /// Its type.
    pub scalar_type: ScalarType,
    /// Its causality.
    pub causality: Causality,
}

/// A model's identity and variable table, with what is derived from it.
#[derive(Debug)]
pub struct ModelTable {
    info: ModelInfo,
    guid: String,
    /// Per value reference (dense: value references are small integers).
    index: Vec<Option<Slot>>,
}

impl ModelTable {
    /// Derives the GUID and the index from `info`.
    pub fn new(info: ModelInfo) -> Self {
        let size = info
            .variables
            .iter()
            .map(|v| v.value_reference as usize + 1)
            .max()
            .unwrap_or(0);
        let mut index = vec![None; size];
        for (position, v) in info.variables.iter().enumerate() {
            index[v.value_reference as usize] = Some(Slot {
                position,
                scalar_type: v.scalar_type,
                causality: v.causality,
            });
        }
        let guid = info.guid();
        ModelTable { info, guid, index }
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
