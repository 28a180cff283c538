//! The colours of the things a recording draws, as RGB.

/// A hop of a chain that matches the reference.
pub const HOP_MATCHES: [u8; 3] = [60, 200, 90];
/// The faulty hop and every hop after it.
pub const HOP_FAULTY: [u8; 3] = [235, 60, 50];
/// A hop with no reference to compare with.
pub const HOP_UNKNOWN: [u8; 3] = [150, 160, 185];
/// Frame labels.
pub const LABEL: [u8; 3] = [220, 220, 230];
/// Where each chain puts the probe point.
pub const PROBE: [u8; 3] = [255, 200, 40];
/// Where the reference chain puts it.
pub const REFERENCE_PROBE: [u8; 3] = [80, 200, 255];
/// A miss: the line from the reference's probe to the chain's, and from the program's
/// target to its observed point.
pub const MISS: [u8; 3] = [240, 70, 70];
/// Where the program sent something.
pub const PROGRAM_TARGET: [u8; 3] = [60, 220, 90];
/// Where it ended up.
pub const PROGRAM_OBSERVED: [u8; 3] = [240, 60, 200];

/// A perturbation test's colours, named as its 3D view's title names them.
pub mod perturb {
    /// The Monte Carlo cloud (translucent, so the ellipsoid and the point show through).
    pub const CLOUD: [u8; 4] = [90, 170, 255, 110];
    /// The 95 % ellipsoid.
    pub const ELLIPSOID: [u8; 3] = [255, 255, 255];
    /// The dominant edge.
    pub const DOMINANT: [u8; 3] = [255, 140, 0];
    /// Where the point lands.
    pub const POINT: [u8; 3] = [255, 200, 40];
}

/// A diagnosis recording's colours, named as its 3D view's title names them.
pub mod diagnosis {
    /// The true points.
    pub const GREEN: [u8; 3] = [40, 200, 80];
    /// The observed points and their misses.
    pub const RED: [u8; 3] = [230, 50, 40];
    /// The chain's frames as stored (and any hypothesis past the ranked colours).
    pub const GREY: [u8; 3] = [150, 150, 150];
    /// The chain's frames as the best hypothesis corrects them.
    pub const BLUE: [u8; 3] = [60, 140, 255];
    /// Hypotheses 1, 2, 3, ... (the best is the strongest).
    pub const RANKS: [[u8; 3]; 5] = [
        BLUE,
        [250, 190, 40],
        [200, 110, 230],
        [120, 220, 220],
        [240, 140, 160],
    ];
}
