//! # pfric-references: independent reference solutions for the film-solver
//! validation cases (`VALIDATION.md`, "Film solver", items 1-6)
//!
//! Test support (publish = false, a dev-dependency of the CLI's integration
//! tests): one module per reference problem, each with its known solution
//! and the self-tests that hold it against quadrature or an independent
//! solver. `std` only; nothing here calls the production crates, so what it
//! computes is independent of the code under test.
//!
//! Every function here is a closed form, a series or a quadrature derived by
//! hand (derivations summarised in the doc comments, textbook sources named).
//! Inputs and outputs are SI (m, m/s, Pa s, Pa, N); pressures are gauge
//! pressures above the boundary/ambient pressure unless a function says
//! otherwise (the cavitation references of section 6 use absolute pressures,
//! because their cavitation pressure is absolute).
//!
//! Common conventions
//! - Reynolds equation for incompressible, isoviscous films, surfaces with
//!   tangential speeds `u_lower` (at z = 0) and `u_upper` (at z = h):
//!   `d/dx(h^3/(12 mu) dp/dx) = (u_lower + u_upper)/2 dh/dx` (+ `dh/dt`),
//!   volume flux per unit width `q = (u_lower + u_upper) h/2 - h^3/(12 mu) dp/dx`.
//! - Velocity profile `u(z) = u_l (1 - z/h) + u_u z/h + (1/(2 mu)) dp/dx (z^2 - z h)`.
//!   Traction (x-component) the film exerts on the lower surface
//!   `tau_l = +mu du/dz|_0 = mu (u_u - u_l)/h - (h/2) dp/dx`; on the upper surface
//!   `tau_u = -mu du/dz|_h = mu (u_l - u_u)/h - (h/2) dp/dx`.
//!   For a moving lower surface (`u_l = U`) and a stationary upper one these
//!   are the brief's `-mu U/h - (h/2) p'` (moving) and `+mu U/h - (h/2) p'`
//!   (stationary).
//!
//! Sources: B. J. Hamrock, S. R. Schmid, B. O. Jacobson, *Fundamentals of
//! Fluid Film Lubrication*, 2nd ed., Dekker 2004 (ch. 8 slider bearings,
//! ch. 9 squeeze films, ch. 10 journal bearings, rigid-cylinder solution of
//! Martin 1916 in the EHL chapters); M. M. Khonsari, E. R. Booser, *Applied
//! Tribology*, 2nd ed., Wiley 2008 (Ocvirk and Sommerfeld solutions);
//! O. Pinkus, B. Sternlicht, *Theory of Hydrodynamic Lubrication*, 1961
//! (Sommerfeld substitution, Swift-Stieber condition); A. A. Raimondi,
//! J. Boyd, ASLE Trans. 1 (1958) 159-209 (finite journal bearings);
//! A. Almqvist, J. Fabricius, R. Larsson, P. Wall, J. Tribol. 136 (2014)
//! 011706 (pocketed-pad JFO benchmark); H. G. Elrod, J. Lubr. Technol. 103
//! (1981) 350 (mass-conserving cavitation).

pub mod cylinder_plane;
pub mod finite_slider;
pub mod inclined_slider;
pub mod jfo;
pub mod journal;
pub mod numerics;
pub mod squeeze;

pub use cylinder_plane::*;
pub use finite_slider::*;
pub use inclined_slider::*;
pub use jfo::*;
pub use journal::*;
pub use squeeze::*;

#[cfg(test)]
mod headline;
