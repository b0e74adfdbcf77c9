//! Physical and control parameters of the slewing beam, with their ranges.

use std::fmt;

/// Largest number of assumed modes the model supports.
pub const MAX_MODES: usize = 20;

/// Declares an enumeration of the interface (a parameter whose values are
/// named items, 1, 2, …): the Rust enum with its items in order (`ALL`),
/// each item's interface name, value and description, what the choice is
/// about (`DESCRIPTION`), the (name, value, description) triples of the
/// model description (`items`), and `from_value`, whose error names the
/// parameter and the allowed items.
macro_rules! interface_enum {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            parameter: $parameter:literal,
            about: $about:literal,
            allowed: $allowed:literal,
            $( $(#[$item_meta:meta])* $item:ident = $value:literal, $text:literal, $description:literal; )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name {
            $( $(#[$item_meta])* $item, )+
        }

        impl $name {
            /// Every item, in the order of their interface values from 1.
            pub const ALL: [$name; [$($value),+].len()] = [$($name::$item),+];

            /// What the choice is about, in a sentence.
            pub const DESCRIPTION: &'static str = $about;

            /// The interface name.
            pub const fn name(self) -> &'static str {
                match self {
                    $($name::$item => $text,)+
                }
            }

            /// The interface value, from 1.
            pub const fn value(self) -> i32 {
                match self {
                    $($name::$item => $value,)+
                }
            }

            /// What it is, in a sentence.
            pub const fn description(self) -> &'static str {
                match self {
                    $($name::$item => $description,)+
                }
            }

            /// (name, value, description) of every item, in order.
            pub fn items() -> [(&'static str, i32, &'static str); [$($value),+].len()] {
                $name::ALL.map(|i| (i.name(), i.value(), i.description()))
            }

            /// The item of an interface value; another value names the items.
            pub fn from_value(value: i32) -> Result<$name, $crate::params::ParameterError> {
                $name::ALL
                    .into_iter()
                    .find(|i| i.value() == value)
                    .ok_or_else(|| $crate::params::ParameterError {
                        name: $parameter,
                        value: value.to_string(),
                        allowed: $allowed,
                    })
            }
        }
    };
}
pub(crate) use interface_enum;

interface_enum! {
    /// The assumed shapes of the beam's deflection.
    pub enum Basis {
        parameter: "basis",
        about: "The assumed shapes of the beam's deflection",
        allowed: "clamped_free (1), clamped_payload (2), system (3)",
        /// The clamped-free beam's modes (the thesis's basis).
        ClampedFree = 1, "clamped_free", "The clamped-free beam's modes (the thesis's basis)";
        /// The modes of the clamped beam carrying the tip mass at its free
        /// end: the clamped-free ones without a tip mass, and far faster to
        /// converge with one.
        ClampedPayload = 2, "clamped_payload", "The modes of the clamped beam carrying the tip mass at its end (the clamped-free ones without a tip mass)";
        /// The natural modes of the whole free system: the hub's inertia at
        /// the beam's pinned end, the beam, the tip mass. Every retained
        /// frequency is the exact one at any N.
        System = 3, "system", "The natural modes of the whole free system (hub, beam, tip mass): every retained frequency exact at any n_modes";
    }
}

/// Everything that defines one configuration of the beam and its controller.
///
/// Field names follow `shared/spec/fmu-interface.md`; the defaults are the
/// thesis beam (Table II) with the thesis controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// Beam length `L` (m), > 0.
    pub length: f64,
    /// Bending stiffness `EI` (N·m²), > 0.
    pub ei: f64,
    /// Mass per unit length `rho` (kg/m), > 0.
    pub rho: f64,
    /// Point mass at the free end (kg), ≥ 0.
    pub tip_mass: f64,
    /// Hub and rotor inertia about the axis (kg·m²), ≥ 0.
    pub hub_inertia: f64,
    /// Viscous friction of the hub's bearing (N·m·s/rad), ≥ 0: a torque
    /// −hub_damping θ̇ on the hub. A property of the plant: the pole
    /// placement's design does not know it.
    pub hub_damping: f64,
    /// Coulomb friction of the hub's bearing (N·m), ≥ 0: the hub sticks
    /// while the torque that holds it is within it
    /// ([`crate::plant::friction`]; the linear systems do not have it).
    pub hub_friction: f64,
    /// Number of assumed modes, 1 ..= [`MAX_MODES`].
    pub n_modes: usize,
    /// Which shapes the assumed modes are.
    pub basis: Basis,
    /// Structural damping ratio of every flexible mode, 0 ≤ zeta < 1.
    pub zeta: f64,
    /// Whether the pole-placement state feedback is applied.
    pub control_enabled: bool,
    /// Closed-loop damping ratio of every pole pair, 0 < zeta_c < 1.
    pub zeta_c: f64,
    /// Closed-loop natural frequency of the rigid-body pair (rad/s), > 0.
    pub omega_r: f64,
    /// Where the strain gauge of [`crate::Output::GaugeMoment`] sits, m from
    /// the root, 0 ≤ gauge_position ≤ L.
    pub gauge_position: f64,
}

impl Parameters {
    /// The thesis beam (Table II) with the thesis controller.
    pub const DEFAULT: Parameters = Parameters {
        length: 5.0,
        ei: 14.7917,
        rho: 0.27126,
        tip_mass: 0.0,
        hub_inertia: 0.0,
        hub_damping: 0.0,
        hub_friction: 0.0,
        n_modes: 2,
        basis: Basis::ClampedPayload,
        zeta: 0.01,
        control_enabled: false,
        zeta_c: 0.5,
        omega_r: 2.0,
        gauge_position: 0.5,
    };
}

impl Parameters {
    /// The thesis beam in the `system` basis, whose every retained frequency
    /// is the free system's exact one: what FlexibleBeam and BeamController
    /// start from. [`Parameters::DEFAULT`] keeps the thesis's clamped shapes
    /// for its figures.
    pub const RECOMMENDED: Parameters = Parameters {
        basis: Basis::System,
        ..Parameters::DEFAULT
    };
}

impl Default for Parameters {
    fn default() -> Self {
        Parameters::DEFAULT
    }
}

/// A parameter value outside its allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterError {
    /// Interface name of the parameter (`L`, `EI`, `n_modes`, ...).
    pub name: &'static str,
    /// The offending value, as text.
    pub value: String,
    /// The allowed range, as text.
    pub allowed: &'static str,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter {} = {} is out of range: allowed {}",
            self.name, self.value, self.allowed
        )
    }
}

impl std::error::Error for ParameterError {}

/// The range a real parameter must lie in.
#[derive(Debug, Clone, Copy)]
enum Range {
    /// 0 < x < ∞
    Positive,
    /// 0 ≤ x < ∞
    NonNegative,
    /// 0 ≤ x < 1
    HalfOpenUnit,
    /// 0 < x < 1
    OpenUnit,
}

impl Range {
    fn contains(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Range::Positive => x > 0.0,
                Range::NonNegative => x >= 0.0,
                Range::HalfOpenUnit => (0.0..1.0).contains(&x),
                Range::OpenUnit => x > 0.0 && x < 1.0,
            }
    }

    fn text(self) -> &'static str {
        match self {
            Range::Positive => "finite and > 0",
            Range::NonNegative => "finite and >= 0",
            Range::HalfOpenUnit => "0 <= value < 1",
            Range::OpenUnit => "0 < value < 1",
        }
    }
}

fn check(name: &'static str, value: f64, range: Range) -> Result<(), ParameterError> {
    if range.contains(value) {
        Ok(())
    } else {
        Err(ParameterError {
            name,
            value: format!("{value}"),
            allowed: range.text(),
        })
    }
}

impl Parameters {
    /// Checks every parameter against its range; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParameterError> {
        check("L", self.length, Range::Positive)?;
        check("EI", self.ei, Range::Positive)?;
        check("rho", self.rho, Range::Positive)?;
        check("tip_mass", self.tip_mass, Range::NonNegative)?;
        check("hub_inertia", self.hub_inertia, Range::NonNegative)?;
        check("hub_damping", self.hub_damping, Range::NonNegative)?;
        check("hub_friction", self.hub_friction, Range::NonNegative)?;
        if !(1..=MAX_MODES).contains(&self.n_modes) {
            return Err(ParameterError {
                name: "n_modes",
                value: self.n_modes.to_string(),
                allowed: "1 <= n_modes <= 20",
            });
        }
        check("zeta", self.zeta, Range::HalfOpenUnit)?;
        check("zeta_c", self.zeta_c, Range::OpenUnit)?;
        check("omega_r", self.omega_r, Range::Positive)?;
        let g = self.gauge_position;
        if !(g.is_finite() && (0.0..=self.length).contains(&g)) {
            return Err(ParameterError {
                name: "gauge_position",
                value: format!("{g}"),
                allowed: "0 <= gauge_position <= L",
            });
        }
        Ok(())
    }

    /// Checks an `n_modes` value given as a signed integer (as an importer sets it).
    pub fn n_modes_from_i64(value: i64) -> Result<usize, ParameterError> {
        match usize::try_from(value) {
            Ok(n) if (1..=MAX_MODES).contains(&n) => Ok(n),
            _ => Err(ParameterError {
                name: "n_modes",
                value: value.to_string(),
                allowed: "1 <= n_modes <= 20",
            }),
        }
    }

    /// Inertia of the equivalent rigid link about the axis: rho L³/3 + tip_mass L² + hub_inertia.
    pub fn rigid_inertia(&self) -> f64 {
        let l = self.length;
        self.rho * l.powi(3) / 3.0 + self.tip_mass * l * l + self.hub_inertia
    }
}
