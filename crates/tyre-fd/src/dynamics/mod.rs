//! Belt dynamics under the moving contact forces, eq. 23 and 24 (being built).
