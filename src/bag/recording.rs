//! Rerun recording of a bag audit (placeholder, filled in below).
