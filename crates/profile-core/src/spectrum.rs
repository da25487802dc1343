//! One-third-octave band spectra (being built).
