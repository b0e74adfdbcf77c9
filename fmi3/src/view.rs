//! The variable table as FMI 3.0 sees it: one value reference per row (an
//! array is one variable whose length is the value of a structural
//! parameter), the independent variable `time` at value reference 0, and
//! the continuous states at their actual sizes.

use fmi_core::{
    Causality, ModelTable, ScalarType, StateRow, Value, ValueReference, Values, Variable,
};

/// The value reference of the independent variable `time`.
pub const TIME: ValueReference = 0;

/// The FMI 3.0 value reference of the table row at `position` (time is 0).
pub const fn value_reference(position: usize) -> ValueReference {
    position as ValueReference + 1
}

/// The table row of an FMI 3.0 value reference, if it is one (not time).
#[inline]
pub fn position(table: &ModelTable, vr: ValueReference) -> Option<usize> {
    let p = (vr as usize).checked_sub(1)?;
    (p < table.info().variables.len()).then_some(p)
}

/// Whether the row at `position` is a structural parameter: an Integer
/// parameter that gives an array's length.
pub fn is_structural(table: &ModelTable, position: usize) -> bool {
    let vars = &table.info().variables;
    let v = &vars[position];
    v.causality == Causality::Parameter
        && v.scalar_type == ScalarType::Int32
        && vars
            .iter()
            .any(|w| w.dimension.is_some_and(|d| d.length == v.value_reference))
}

/// The FMI 3.0 type of the row at `position`: its own, but for an
/// Enumeration (stored as Int32, read and written as Int64) and a
/// structural parameter (stored as Int32, a UInt64: section 2.4.7.5).
pub fn type_of(table: &ModelTable, position: usize) -> ScalarType {
    let v = &table.info().variables[position];
    match (v.scalar_type, v.declared_type.is_some()) {
        (ScalarType::Int32, _) if is_structural(table, position) => ScalarType::UInt64,
        (ScalarType::Int32, true) => ScalarType::Int64,
        (t, _) => t,
    }
}

/// The FMI 3.0 type name of the row at `position`, as its getters and
/// setters name it.
pub fn type_name(table: &ModelTable, position: usize) -> &'static str {
    type_of(table, position).name()
}

/// Per row, what the layer asks on every get and set: its type and whether
/// it is a structural parameter (computed once per instance).
#[derive(Debug, Clone)]
pub struct View {
    rows: Vec<(ScalarType, bool)>,
}

impl View {
    /// The view of `table`.
    pub fn new(table: &ModelTable) -> Self {
        let rows = (0..table.info().variables.len())
            .map(|p| (type_of(table, p), is_structural(table, p)))
            .collect();
        View { rows }
    }

    /// The type of row `position`.
    #[inline]
    pub fn type_of(&self, position: usize) -> ScalarType {
        self.rows[position].0
    }

    /// Whether row `position` is a structural parameter.
    #[inline]
    pub fn is_structural(&self, position: usize) -> bool {
        self.rows[position].1
    }

    /// Whether the model has a structural parameter.
    pub fn has_structural(&self) -> bool {
        self.rows.iter().any(|r| r.1)
    }
}

/// The number of values of variable `v` with the structural parameters in `values`.
#[inline]
pub fn len(v: &Variable, values: &Values) -> usize {
    match v.dimension {
        None => 1,
        Some(d) => match values.get(d.length) {
            Some(Value::Int32(n)) if n >= 1 => (n as usize).min(d.max),
            _ => d.max,
        },
    }
}

/// The continuous states at their actual sizes, into `out` (its buffer
/// reused): for each state of the table, its rows, where its values are in
/// the model's (largest-size) layout, where they go in the compact one, and
/// how many there are.
pub fn states(table: &ModelTable, values: &Values, out: &mut Vec<(StateRow, usize, usize)>) {
    out.clear();
    let mut at = 0;
    for s in table.states() {
        let n = len(&table.info().variables[s.state], values);
        out.push((*s, at, n));
        at += n;
    }
}

/// Copies the model's layout `padded` into the compact `out` (its length
/// the sum of the sizes in `layout`).
pub fn compact(layout: &[(StateRow, usize, usize)], padded: &[f64], out: &mut [f64]) {
    for (row, at, n) in layout {
        out[*at..at + n].copy_from_slice(&padded[row.offset..row.offset + n]);
    }
}

/// Copies the compact `x` into the model's layout `padded` (the entries
/// beyond the actual sizes left as they are).
pub fn expand(layout: &[(StateRow, usize, usize)], x: &[f64], padded: &mut [f64]) {
    for (row, at, n) in layout {
        padded[row.offset..row.offset + n].copy_from_slice(&x[*at..at + n]);
    }
}
