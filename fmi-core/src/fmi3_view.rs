//! The variable table as FMI 3.0 sees it: one value reference per row (an
//! array is one variable whose length is the value of a structural
//! parameter), the independent variable `time` at value reference 0, and
//! the continuous states at their actual sizes.

use crate::{ModelTable, ScalarType, StateRow, Value, ValueReference, Values, Variable};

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

/// Whether the row at `position` is a structural parameter, as its
/// declaration says ([`Variable::structural`](crate::Variable::structural)).
pub fn is_structural(table: &ModelTable, position: usize) -> bool {
    table.info().variables[position].structural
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::{EnumerationType, ModelInfo, Variable};

    crate::variables! {
        /// A model with every kind of row the view reads differently.
        enum Var {
            N => Variable::parameter("n", 2, "Length").structural().min(1.0).max(3.0),
            Mode => Variable::enumeration("mode", "Modes", 1, "A choice"),
            K => Variable::parameter("k", 4, "A plain Integer"),
            X[3] => Variable::local("x", "States").array(Var::N.vr()),
            DerX[3] => Variable::local("der(x)", "").array(Var::N.vr()).derivative_of(Var::X.vr()),
            Y => Variable::local("y", "A scalar state"),
            DerY => Variable::local("der(y)", "").derivative_of(Var::Y.vr()),
        }
    }

    fn table() -> Arc<ModelTable> {
        let info = ModelInfo::new("View", Var::rows()).enumerations(vec![EnumerationType::new(
            "Modes",
            "",
            &[("a", 1, ""), ("b", 2, "")],
        )]);
        info.check().expect("the test table is valid");
        Arc::new(ModelTable::new(info))
    }

    #[test]
    fn value_references_are_the_rows_after_time() {
        let t = table();
        let rows = t.info().variables.len();
        assert_eq!(position(&t, TIME), None);
        for p in 0..rows {
            assert_eq!(position(&t, value_reference(p)), Some(p));
        }
        assert_eq!(position(&t, value_reference(rows)), None);
        assert_eq!(position(&t, ValueReference::MAX), None);
    }

    #[test]
    fn the_types_are_fmi3s() {
        // FMI 3.0 section 2.4.7.5: a Dimension's structural parameter is a
        // UInt64; an enumeration is accessed with fmi3Get/SetInt64 (section
        // 2.4.7.4); every other type is the table's.
        let t = table();
        let view = View::new(&t);
        let row = |v: Var| v as usize;
        assert_eq!(type_of(&t, row(Var::N)), ScalarType::UInt64);
        assert_eq!(type_of(&t, row(Var::Mode)), ScalarType::Int64);
        assert_eq!(type_of(&t, row(Var::K)), ScalarType::Int32);
        assert_eq!(type_of(&t, row(Var::X)), ScalarType::Float64);
        assert!(view.is_structural(row(Var::N)) && view.has_structural());
        assert!(!view.is_structural(row(Var::K)) && !view.is_structural(row(Var::Mode)));
        for p in 0..t.info().variables.len() {
            assert_eq!(view.type_of(p), type_of(&t, p));
        }
    }

    #[test]
    fn arrays_take_the_structural_parameters_value() {
        let t = table();
        let mut values = Values::defaults(&t);
        let x = &t.info().variables[Var::X as usize];
        assert_eq!(len(x, &values), 2);
        values.store(Var::N.vr(), 3);
        assert_eq!(len(x, &values), 3);
        // Out of range (refused by the setters) or not an Integer: the
        // largest size, never more.
        values.store(Var::N.vr(), 7);
        assert_eq!(len(x, &values), 3);
        values.store(Var::N.vr(), 0);
        assert_eq!(len(x, &values), 3);
        assert_eq!(len(&t.info().variables[Var::Y as usize], &values), 1);
    }

    #[test]
    fn the_compact_states_are_the_actual_sizes_in_order() {
        // With n = 2 of at most 3: x[1], x[2], then y; x[3] stays as it was.
        let t = table();
        let values = Values::defaults(&t);
        let mut layout = Vec::new();
        states(&t, &values, &mut layout);
        let sizes: Vec<(usize, usize)> = layout.iter().map(|(_, at, n)| (*at, *n)).collect();
        assert_eq!(sizes, [(0, 2), (2, 1)]);
        let padded = [1.0, 2.0, 3.0, 4.0];
        let mut compacted = [0.0; 3];
        compact(&layout, &padded, &mut compacted);
        assert_eq!(compacted, [1.0, 2.0, 4.0]);
        let mut back = [9.0; 4];
        expand(&layout, &[5.0, 6.0, 7.0], &mut back);
        assert_eq!(back, [5.0, 6.0, 9.0, 7.0]);
    }
}
