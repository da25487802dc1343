//! (filled in once the CAPTIF reader lands)
