//! Normalised rest-to-rest polynomial profiles on Γ ∈ [0, 1]: H(Γ) rises from 0 to 1 with
//! zero velocity and acceleration at both ends. With Γ = t/T and H = s/S the physical
//! motion is s = S·H, v = S/T·V, a = S/T²·A, j = S/T³·J (paper eqs. 2–5; the paper's
//! "V = vS/s" is a typo for V = vT/S).

/// A normalised motion law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Profile {
    /// The 3-4-5 quintic of the paper: H = 10Γ³ − 15Γ⁴ + 6Γ⁵ (jerk is ±60 at the ends).
    Quintic,
    /// The 4-5-6-7 septic: H = 35Γ⁴ − 84Γ⁵ + 70Γ⁶ − 20Γ⁷, zero jerk at both ends.
    Septic,
}

impl Profile {
    /// (H, V, A, J) at Γ, clamped to [0, 1] so times outside the motion hold the end state.
    #[inline(always)]
    pub fn eval(self, gamma: f64) -> [f64; 4] {
        let g = gamma.clamp(0.0, 1.0);
        match self {
            // Written in the factored forms V = 30Γ²(1−Γ)², A = 60Γ(1−Γ)(1−2Γ): they vanish
            // exactly at the ends, so the held end state has exactly zero rates.
            Profile::Quintic => {
                let u = 1.0 - g;
                let gu = g * u;
                let h = g * g * g * (10.0 + g * (-15.0 + 6.0 * g));
                let v = 30.0 * gu * gu;
                let a = 60.0 * gu * (1.0 - 2.0 * g);
                let j = if (0.0..=1.0).contains(&gamma) {
                    60.0 * (1.0 - 6.0 * gu)
                } else {
                    0.0
                };
                [h, v, a, j]
            }
            Profile::Septic => {
                let u = 1.0 - g;
                let gu = g * u;
                let g4 = g * g * g * g;
                let h = g4 * (35.0 + g * (-84.0 + g * (70.0 - 20.0 * g)));
                let v = 140.0 * gu * gu * gu;
                let a = 420.0 * gu * gu * (1.0 - 2.0 * g);
                // J = 840Γ(1−Γ)(1 − 5Γ + 5Γ²)
                let j = 840.0 * gu * (1.0 - 5.0 * gu);
                [h, v, a, j]
            }
        }
    }

    /// Peak of |V| over [0, 1]: 15/8 = 1.875 (quintic, at Γ = ½), 35/16 = 2.1875 (septic).
    pub fn peak_velocity(self) -> f64 {
        match self {
            Profile::Quintic => 1.875,
            Profile::Septic => 2.1875,
        }
    }

    /// Peak of |A| over [0, 1]: 10/√3 ≈ 5.7735 at Γ = ½ ∓ √3/6 (quintic);
    /// 84/(5√5) ≈ 7.5132 at Γ = ½ ∓ 1/(2√5) (septic).
    pub fn peak_acceleration(self) -> f64 {
        match self {
            Profile::Quintic => 10.0 / 3f64.sqrt(),
            Profile::Septic => 84.0 / (5.0 * 5f64.sqrt()),
        }
    }

    /// Peak of |J| over [0, 1]: 60 at the ends (quintic), 52.5 at Γ = ½ (septic).
    pub fn peak_jerk(self) -> f64 {
        match self {
            Profile::Quintic => 60.0,
            Profile::Septic => 52.5,
        }
    }

    /// The name used in files and in Python (`"quintic"`, `"septic"`).
    pub fn name(self) -> &'static str {
        match self {
            Profile::Quintic => "quintic",
            Profile::Septic => "septic",
        }
    }

    /// Parse a name; accepts `quintic`/`3-4-5` and `septic`/`4-5-6-7`.
    pub fn from_name(name: &str) -> crate::Result<Self> {
        match name.to_ascii_lowercase().as_str() {
            "quintic" | "3-4-5" | "345" => Ok(Profile::Quintic),
            "septic" | "4-5-6-7" | "4567" => Ok(Profile::Septic),
            _ => Err(crate::Error::invalid(
                "profile",
                format!("{name:?}"),
                "\"quintic\" (3-4-5) or \"septic\" (4-5-6-7)",
            )),
        }
    }
}
