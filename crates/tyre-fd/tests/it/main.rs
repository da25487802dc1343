//! Integration tests of tyre-fd (one binary, a module per topic).

mod dynamics;
mod forces;
mod static_patch;
