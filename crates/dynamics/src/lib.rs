//! # pfric-dynamics: piston secondary motion and its inputs
//!
//! * [`kinematics`], [`gas`]: slider crank and cylinder pressure;
//! * [`skirt`], [`compliance`]: skirt shape, side meshes, elastic skirt;
//! * [`surfaces`]: the film model's and the wavy crests' tables of a
//!   texture, built once and shared ([`surfaces::SurfaceCache`]);
//! * [`piston`]: the equations of motion (2 x 2 mass matrix);
//! * [`bdf`]: the variable-order BDF integrator;
//! * [`cycle`]: the cycle driver tying them to the films of both sides;
//!
//! * [`lubricant`]: oil viscosity from the Vogel equation (thesis Eq. 4.1/B.5),
//!   density, Cross shear thinning (Eq. E.2), the built-in oils of App. B and
//!   App. E Table 3, user oils and the legacy constant viscosity;
//! * [`liner`]: the liner's Woschni square-root temperature profile (Eq. B.1/B.3)
//!   and the oil temperature at the skirt mid-point or at each skirt node for a
//!   given piston displacement (Eq. B.4).
//!
//! SI units inside (temperatures in deg C as the Vogel constants are), typed
//! errors, no I/O.

pub mod case;
pub mod compliance;
mod coupling;
pub mod cycle;
pub mod error;
pub mod gas;
pub mod kinematics;
pub mod liner;
pub mod lubricant;
pub mod piston;
mod quadrature;
// The reference engine of the crate's tests and benches (tests/cycle.rs,
// benches/cycle.rs): public only for them, not part of the interface.
#[doc(hidden)]
pub mod reference;
pub mod skirt;
pub mod surfaces;

pub use error::DynamicsError;
pub mod bdf;
