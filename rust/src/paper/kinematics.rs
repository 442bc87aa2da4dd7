//! The paper's robot (section 2.1), read as a spatial translational 3-PRP
//! (paper-notes §2).

use crate::kinematics::{Branch, Limits, SpatialParams, SpatialPrp3, Transmission};
use crate::Result;

/// Side BC of the static platform (mm): "the BC of the static platform is 275 mm",
/// section 2.1, read as the side of the equilateral triangle of rails.
pub const RAIL_SIDE_MM: f64 = 275.0;
/// Link length L (mm): "the length of three kinematic pairs is 500 mm", section 2.1.
pub const LINK_LENGTH_MM: f64 = 500.0;
/// Moving-platform circumradius r (mm): 38 mm, section 2.1.
pub const PLATFORM_RADIUS_MM: f64 = 38.0;
/// Rail angles of legs 1, 2, 3 (deg): the paper prints no layout. Leg 3 on +x, legs 1
/// and 2 mirror images about the x–z plane, so q1 ≡ q2 on the paper's y = 0 path ("legs 1
/// and 2 are symmetric and their trajectories are equal", section 4; paper-notes §2).
pub const LEG_ANGLES_DEG: [f64; 3] = [120.0, 240.0, 0.0];
/// Joint → motor ratio: "the ratio of the angles of joints and the angles of servo
/// motor" is 1 (section 4), read as 1° of motor per mm of carriage (paper-notes §2).
pub const TRANSMISSION_DEG_PER_MM: f64 = 1.0;

/// The parameters of the paper's robot: carriages above the platform, no stroke or
/// singularity limits (the paper prints none).
pub fn robot_params() -> SpatialParams {
    SpatialParams {
        rail_radius: SpatialParams::rail_radius_from_side(RAIL_SIDE_MM),
        link_length: LINK_LENGTH_MM,
        platform_radius: PLATFORM_RADIUS_MM,
        leg_angles_deg: LEG_ANGLES_DEG,
        branch: Branch::CarriagesAbove,
        limits: Limits::default(),
        transmission: Transmission {
            deg_per_mm: TRANSMISSION_DEG_PER_MM,
        },
    }
}

/// The paper's robot.
pub fn robot() -> Result<SpatialPrp3> {
    SpatialPrp3::new(robot_params())
}

/// Circumradius of the planar preset's base triangle (mm). The paper's planar reading has
/// no printed geometry (paper-notes §2); 250 mm gives a 433 mm base, the size class of
/// the paper's 275 mm static platform with room for a 610 mm-class robot to turn.
pub const PLANAR_BASE_RADIUS_MM: f64 = 250.0;
/// Platform slot points' radius (mm): the paper's 38 mm platform circumradius, rounded
/// to 40 mm.
pub const PLANAR_PLATFORM_RADIUS_MM: f64 = 40.0;

/// Tilt of each platform slot from the radial direction (deg). Radial slots (0°) all
/// pass through the platform centre: their forward kinematics always has the two
/// solutions φ and φ + 180° and no parallel singularity, a degenerate special case. A
/// 30° tilt gives the generic mechanism.
pub const PLANAR_SLOT_TILT_DEG: f64 = 30.0;

/// The textbook planar 3-PRP preset (prp3's choice, documented here):
/// - rails along the three sides of an equilateral base triangle of circumradius
///   [`PLANAR_BASE_RADIUS_MM`] (inradius 125 mm); rail i lies on the side whose outward
///   normal points at θ_i = −90°, 30°, 150° and runs counter-clockwise (d_i at θ_i + 90°);
/// - slot i through the platform point at radius [`PLANAR_PLATFORM_RADIUS_MM`] and angle
///   θ_i, tilted by [`PLANAR_SLOT_TILT_DEG`] from radial (e_i at θ_i + 30°);
/// - q_i = 0 where rail i meets slot i at the home pose (0, 0, 0°), so home is q = 0;
/// - serial singularities at φ = 60° and φ = −120° (every slot parallel to its rail; the
///   sliders run off to infinity and the parallel measure vanishes there too). The
///   preset's 120° symmetry keeps the sum of the sliders' slot offsets independent of
///   translation, so its parallel measure has one sign per orientation: no other
///   parallel singularity (an asymmetric variant has them, see the tests);
/// - length scale ℓ = 125 mm (the inradius: the legs' lever arm about the centre) for
///   the condition number and the parallel measure; working mode = the home pose's
///   (det J_x > 0 there).
pub fn planar_params() -> crate::kinematics::PlanarParams {
    let inradius = PLANAR_BASE_RADIUS_MM / 2.0;
    let theta = [-90.0f64, 30.0, 150.0];
    let dir = |deg: f64| {
        let a = deg.to_radians();
        [a.cos(), a.sin()]
    };
    // Rail i: inradius·u + s·d; slot i at home: r_p·u + t·e. Their meeting point is A_i.
    let rail_point = |t: f64| {
        let (u, d, e) = (dir(t), dir(t + 90.0), dir(t + PLANAR_SLOT_TILT_DEG));
        let w = [
            (PLANAR_PLATFORM_RADIUS_MM - inradius) * u[0],
            (PLANAR_PLATFORM_RADIUS_MM - inradius) * u[1],
        ];
        // inradius·u + s·d = r_p·u + t·e  ⇒  s·d − t·e = w; s by Cramer's rule.
        let det = -d[0] * e[1] + d[1] * e[0];
        let s = (-w[0] * e[1] + w[1] * e[0]) / det;
        [inradius * u[0] + s * d[0], inradius * u[1] + s * d[1]]
    };
    crate::kinematics::PlanarParams {
        rail_points: theta.map(rail_point),
        rail_angles_deg: theta.map(|t| t + 90.0),
        slot_points: theta.map(|t| {
            let u = dir(t);
            [
                PLANAR_PLATFORM_RADIUS_MM * u[0],
                PLANAR_PLATFORM_RADIUS_MM * u[1],
            ]
        }),
        slot_angles_deg: theta.map(|t| t + PLANAR_SLOT_TILT_DEG),
        length_scale: inradius,
        mode: crate::kinematics::AssemblyMode::Positive,
        limits: Limits::default(),
        transmission: Transmission::default(),
    }
}

/// The planar 3-PRP preset of [`planar_params`].
pub fn planar_robot() -> Result<crate::kinematics::PlanarPrp3> {
    crate::kinematics::PlanarPrp3::new(planar_params())
}
