//! Integration tests of tyre-fd (one binary, a module per topic).

mod consistent;
mod dynamics;
mod forces;
mod road_law;
mod static_patch;
