//! The columns of the three CSV files of a run directory. The writers in `swarm-lockstep` write
//! these headers and the report looks its columns up by these names: a column is renamed, added
//! or given to a new model here, once (and [`crate::SCHEMA_VERSION`] goes up with it).

/// Joins column names into a header line (no newline).
fn join<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    names.into_iter().collect::<Vec<_>>().join(",")
}

/// `timeseries.csv`: one row per agent per tick, the four tracking errors, the input-box
/// violation, then the state x0..x{nx-1} and the applied input u0..u{nu-1}. The widths are the
/// largest nx and nu of the swarm; an agent with a smaller model leaves its extra cells empty.
pub mod timeseries {
    /// The file's name in a run directory.
    pub const FILE: &str = "timeseries.csv";
    /// Time t_k, s (`{:.6}`).
    pub const T: &str = "t";
    /// Agent id i, from 1.
    pub const AGENT: &str = "agent";
    /// ‖x_i − ξ₀ − Δ_i‖.
    pub const FORM_ERR: &str = "form_err";
    /// ‖ξ̂_i − ξ₀‖.
    pub const XI_ERR: &str = "xi_err";
    /// ‖Ŝ_i − S₀‖_F.
    pub const S_ERR: &str = "S_err";
    /// ‖Δ̂_i − Δ_i‖.
    pub const DELTA_ERR: &str = "delta_err";
    /// Distance of u_i from its box.
    pub const U_VIOLATION: &str = "u_violation";
    /// The columns every model has, in file order.
    pub const FIXED: [&str; 7] = [T, AGENT, FORM_ERR, XI_ERR, S_ERR, DELTA_ERR, U_VIOLATION];

    /// Position of a column of [`FIXED`] in every row.
    pub fn position(name: &str) -> Option<usize> {
        FIXED.iter().position(|c| *c == name)
    }

    /// State component c.
    pub fn x(c: usize) -> String {
        format!("x{c}")
    }

    /// Input component c.
    pub fn u(c: usize) -> String {
        format!("u{c}")
    }

    /// Every column of a swarm whose largest model has `nx` states and `nu` inputs.
    pub fn names(nx: usize, nu: usize) -> Vec<String> {
        FIXED.iter().map(|s| s.to_string()).chain((0..nx).map(x)).chain((0..nu).map(u)).collect()
    }

    /// The header line.
    pub fn header(nx: usize, nu: usize) -> String {
        super::join(names(nx, nu).iter().map(String::as_str))
    }

    /// The columns a swarm of 6-DOF quadrotors (Chapter 5) adds after the inputs, in file
    /// order. The attitude and rates are x6..x11, the desired angles (φᵈ, θᵈ, ψᵈ) u1..u3.
    /// `_true`: the parameter's true value under the actuator fault in force (spec §2.4, §2.7).
    pub const SIX_DOF: [&str; 33] = [
        "pos_err", // ‖ζᵢ − ζ₀ − Δᵢ₀‖, m
        "thrust",  // total thrust the rotors delivered, N
        "rotor1",  // rotor thrusts after fault and clip, N
        "rotor2",
        "rotor3",
        "rotor4",
        "rotor_sat_s", // time any rotor has spent at its clip since t = 0, s
        "tau_x",       // torques the rotors delivered (τ_φ, τ_θ, τ_ψ), N·m
        "tau_y",
        "tau_z",
        "theta_zeta", // ϑ̂_ζ (5.22a) and ϑ_ζ = m/ϑ_cl
        "theta_zeta_true",
        "theta0_zeta_x", // ϑ̂⁰_ζ (5.22b), m/s²
        "theta0_zeta_y",
        "theta0_zeta_z",
        "theta0_zeta_true_x", // ϑ⁰_ζ = m⁻¹ r(η) ϑ_F0
        "theta0_zeta_true_y",
        "theta0_zeta_true_z",
        "thetaa_zeta_x", // ϑ̂ᵃ_ζ (5.22c): no true value (a neighbour mismatch)
        "thetaa_zeta_y",
        "thetaa_zeta_z",
        "theta_omega_x", // ϑ̂_ω (5.29a) and ϑ_ω = J/ϑ_cl, kg·m²
        "theta_omega_y",
        "theta_omega_z",
        "theta_omega_true_x",
        "theta_omega_true_y",
        "theta_omega_true_z",
        "theta0_omega_x", // ϑ̂⁰_ω (5.29b) and ϑ⁰_ω = J⁻¹ϑ_τ0, rad/s²
        "theta0_omega_y",
        "theta0_omega_z",
        "theta0_omega_true_x",
        "theta0_omega_true_y",
        "theta0_omega_true_z",
    ];

    /// The columns Chapter 3's vehicle adds after the inputs (its command u_c is u0..), in file
    /// order, three channels each (a vehicle with fewer leaves the rest empty). `_true`: the
    /// parameter's true value under the input fault in force (healthy: Θ = I, ϑ⁰ = 0).
    pub const CHAPTER3: [&str; 21] = [
        "track_err", // ‖e‖ = ‖y − yᵈ‖, y = x₁ and yᵈ = (C₀ξ₀)₁ (the first n entries)
        "e0",        // e = y − yᵈ per channel
        "e1",
        "e2",
        "uc_violation", // distance of u_c from the tightened set Ω_uc (3.4)
        "ua0",          // the applied input u = Θ⁻¹u_c + ϑ⁰ the vehicle received
        "ua1",
        "ua2",
        "ua_violation", // distance of u from Ω_u (3.2), the agent's [u_min, u_max]
        "theta_hat0",   // ϑ̂ᵢ (3.12a) and ϑᵢ
        "theta_hat1",
        "theta_hat2",
        "theta_true0",
        "theta_true1",
        "theta_true2",
        "offset_hat0", // ϑ̂⁰ᵢ (3.12b) and ϑ⁰ᵢ
        "offset_hat1",
        "offset_hat2",
        "offset_true0",
        "offset_true1",
        "offset_true2",
    ];

    /// The header line of a Chapter 3 run.
    pub fn header_chapter3(nx: usize, nu: usize) -> String {
        super::join(names(nx, nu).iter().map(String::as_str).chain(CHAPTER3))
    }

    /// The header line of a 6-DOF swarm.
    pub fn header_six_dof(nx: usize, nu: usize) -> String {
        super::join(names(nx, nu).iter().map(String::as_str).chain(SIX_DOF))
    }
}

/// `mpc.csv`: one row per agent per MPC instant.
pub mod mpc {
    /// The file's name in a run directory.
    pub const FILE: &str = "mpc.csv";
    /// Time of the instant, s.
    pub const T: &str = "t";
    /// Agent id, from 1.
    pub const AGENT: &str = "agent";
    /// Solver status name (`solved`, `max_time`, ..., `unknown`).
    pub const STATUS: &str = "status";
    /// Wall time of the solve, µs.
    pub const SOLVE_US: &str = "solve_us";
    /// Thread CPU time of the solve, µs: the wall time less preemption (a process of many on
    /// few cores is often not running while its solve's wall clock runs).
    pub const SOLVE_CPU_US: &str = "solve_cpu_us";
    /// Solver iterations.
    pub const ITERATIONS: &str = "iterations";
    /// Optimal cost of the instant.
    pub const COST: &str = "cost";
    /// Every column, in file order.
    pub const ALL: [&str; 7] = [T, AGENT, STATUS, SOLVE_US, SOLVE_CPU_US, ITERATIONS, COST];

    /// The header line.
    pub fn header() -> String {
        super::join(ALL)
    }
}

/// `links.csv`: one row per edge per tick, the per-tick increments of the receiver's counters.
pub mod links {
    /// The file's name in a run directory.
    pub const FILE: &str = "links.csv";
    /// Time t_k, s.
    pub const T: &str = "t";
    /// Sender j (0 = the leader).
    pub const FROM: &str = "from";
    /// Receiver i.
    pub const TO: &str = "to";
    /// The edge's faulty weight at t_k.
    pub const WEIGHT: &str = "weight";
    /// Messages delivered.
    pub const DELIVERED: &str = "delivered";
    /// Messages dropped by the link fault.
    pub const DROPPED: &str = "dropped";
    /// Messages corrupted by the link fault.
    pub const CORRUPTED: &str = "corrupted";
    /// Samples the receiver rejected (corrupt, duplicate, stale by sequence, non-finite, malformed).
    pub const REJECTED: &str = "rejected";
    /// Ticks a stale sample was used.
    pub const STALE: &str = "stale";
    /// Ticks the edge was left out of the law.
    pub const LEFT_OUT: &str = "left_out";
    /// 1 healthy, 0.5 stale, 0 left out.
    pub const HEALTH: &str = "health";
    /// Every column, in file order.
    pub const ALL: [&str; 11] = [T, FROM, TO, WEIGHT, DELIVERED, DROPPED, CORRUPTED, REJECTED, STALE, LEFT_OUT, HEALTH];

    /// The header line.
    pub fn header() -> String {
        super::join(ALL)
    }
}
