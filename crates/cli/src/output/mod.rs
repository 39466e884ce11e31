//! What a cycle writes besides its pictures: the per-crank-angle table, the
//! summary and the field snapshots ([`cycle`]), in the units their names end
//! with.

pub mod cycle;
