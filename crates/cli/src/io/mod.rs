//! Output folders: written whole beside their place and renamed into it
//! ([`out_dir`]), so a folder never looks complete when it is not.

pub(crate) mod out_dir;
