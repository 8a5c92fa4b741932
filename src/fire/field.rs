//! [`FireField`]: the mutable state of a test fire — per-cell phase, intensity, agent and
//! temperature — with the burning / extinction / re-ignition update and the agent ledger.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::{check_min, AgentEffect, AgentKind, FireError, FireModel, TestFire};

/// Phase of a burning cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum CellPhase {
    /// Flames on the cell.
    Burning,
    /// No flames.
    Out,
    /// Out, but re-ignition conditions hold; flames return when the timer runs out.
    Reigniting {
        /// Time left before flames return (s).
        remaining_s: f64,
    },
}

impl CellPhase {
    /// Whether the phase is [`CellPhase::Burning`].
    pub fn is_burning(self) -> bool {
        matches!(self, CellPhase::Burning)
    }
}

/// A read-only view of one cell's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellView {
    /// Phase.
    pub phase: CellPhase,
    /// Flame intensity 0..1 (0 unless burning).
    pub intensity: f64,
    /// Fuel intensity 0..1: what the intensity would be without agent.
    pub fuel: f64,
    /// Agent mass on the cell (kg).
    pub agent_kg: f64,
    /// Agent areal density (kg/m²).
    pub agent_kg_m2: f64,
    /// Apparent surface temperature (K), as the thermal camera sees it.
    pub temperature_k: f64,
}

/// Cumulative agent bookkeeping (kg). Invariant, to round-off:
/// `discharged = on cells + lost_ground + lost_structure + lost_range + decayed`,
/// where "on cells" is [`FireField::agent_on_cells_kg`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct AgentLedger {
    /// Agent that left the nozzle (flow × dt summed), plus agent put on cells directly.
    pub discharged_kg: f64,
    /// Landed on the ground.
    pub lost_ground_kg: f64,
    /// Landed on a part that does not burn (stand, tray wall, crib underside).
    pub lost_structure_kg: f64,
    /// Hit nothing within the spray's range.
    pub lost_range_kg: f64,
    /// Was on a cell and decayed there (consumed by flames, evaporated, drained, dried).
    pub decayed_kg: f64,
    /// Agent that landed on a cell while it burned: into its flame zone, where powder acts.
    pub reached_flames_kg: f64,
    /// The part of `decayed_kg` that had landed on a cell that was out (a residue).
    pub residue_decayed_kg: f64,
}

impl AgentLedger {
    /// All agent that never reached a cell (kg).
    pub fn lost_kg(&self) -> f64 {
        self.lost_ground_kg + self.lost_structure_kg + self.lost_range_kg
    }
}

/// Where every kilogram discharged is at one moment (kg); the parts sum to `discharged_kg`
/// to round-off ([`AgentFate::residual_kg`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct AgentFate {
    pub discharged_kg: f64,
    /// Landed on a cell while it burned, into its flame zone (whatever became of it there).
    pub reached_flames_kg: f64,
    /// Landed on a cell that was out and lies there still: on the liquid (class B), on the
    /// crib (class A).
    pub on_fuel_kg: f64,
    /// Landed on a part that does not burn: the tray's rim, the crib's stand and underside.
    pub structure_kg: f64,
    /// Landed on the ground beside the fire, or carried there by the wind.
    pub beside_kg: f64,
    /// Hit nothing within the spray's range.
    pub out_of_range_kg: f64,
    /// Landed on a cell that was out and went from it (blown off, drained, sunk, dried).
    pub decayed_kg: f64,
    /// Raised as a cloud and not settled yet.
    pub airborne_kg: f64,
}

impl AgentFate {
    /// `discharged − Σ parts` (kg): zero up to round-off.
    pub fn residual_kg(&self) -> f64 {
        self.discharged_kg
            - (self.reached_flames_kg
                + self.on_fuel_kg
                + self.structure_kg
                + self.beside_kg
                + self.out_of_range_kg
                + self.decayed_kg
                + self.airborne_kg)
    }
}

/// A connected group of burning cells (see [`FireField::burning_clusters`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FlameCluster {
    /// Cell indices, ascending.
    pub cells: Vec<usize>,
    /// Total area (m²).
    pub area_m2: f64,
    /// Area-weighted centroid of the cell centres (world, m).
    pub centroid: Point3<f64>,
}

/// Outcome of [`FireField::hold`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HoldOutcome {
    /// Field time (s) at which a cell first burned during the hold, if any (the hold stops
    /// there).
    pub reignited_at_s: Option<f64>,
    /// Field time at the end of the hold (s).
    pub end_s: f64,
}

/// The mutable state of a test fire (MuJoCo's `mjData` to [`TestFire`]'s `mjModel`).
///
/// Only *active* cells are updated by [`FireField::step`]: burning, re-igniting, wet, or out and
/// still hot enough to re-ignite by themselves (or next to a burning cell). See the module docs
/// of [`fire`](super) for the cost model.
#[derive(Debug, Clone)]
pub struct FireField {
    fire_label: String,
    n_cells: usize,
    model: FireModel,
    agent_kind: Option<AgentKind>,
    effect: AgentEffect,
    time_s: f64,
    phase: Vec<CellPhase>,
    fuel: Vec<f64>,
    intensity: Vec<f64>,
    agent_kg: Vec<f64>,
    area_m2: Vec<f64>,
    temp_k: Vec<f64>,
    /// Time at which `temp_k` was valid, for inactive cells (closed-form cooling).
    temp_time_s: Vec<f64>,
    burning_nbrs: Vec<u16>,
    active: Vec<u32>,
    is_active: Vec<bool>,
    active_sorted: bool,
    burning: usize,
    reigniting: usize,
    ledger: AgentLedger,
    deposits: u64,
    extinctions: u64,
    reignitions: u64,
    transitions: Vec<(u32, bool)>,
    /// Where the cloud from a strike on cell i settles: (cell, share), shares summing to 1.
    cloud: Vec<Vec<(u32, f64)>>,
    /// The part of each cell's agent that landed while the cell was out (kg).
    residue_kg: Vec<f64>,
    /// Clouds in the air: (field time it settles, the cell struck, kg), oldest first.
    airborne: std::collections::VecDeque<(f64, u32, f64)>,
    /// Cells that have burned, and cells whose flame agent has knocked down.
    burned: Vec<bool>,
    knocked: Vec<bool>,
}

/// How long the powder cloud raised by a strike stays airborne before it settles (s): the
/// wind carries it this long. Chosen: a rebounding cloud settles over the nearby fuel within
/// a few tenths of a second at the jet's speeds.
pub const CLOUD_AIRBORNE_S: f64 = 0.3;

/// For each cell, the cells within 3σ of its centre moved by `drift` (the wind's carry) with
/// their shares of a cloud raised there: ∝ area · exp(−d²/2σ²). Empty when the agent raises
/// no cloud. A cloud carried beyond every cell has an empty row: it settles on the ground.
fn cloud_kernel(
    fire: &TestFire,
    effect: &AgentEffect,
    drift: Vector3<f64>,
) -> Vec<Vec<(u32, f64)>> {
    let cells = fire.cells();
    if effect.cloud_fraction <= 0.0 {
        return vec![Vec::new(); cells.len()];
    }
    let sigma = effect.cloud_radius_m;
    let cutoff2 = 9.0 * sigma * sigma;
    cells
        .iter()
        .map(|from| {
            let centre = from.centre + drift;
            let mut row: Vec<(u32, f64)> = cells
                .iter()
                .enumerate()
                .filter_map(|(j, to)| {
                    let d2 = (to.centre - centre).norm_squared();
                    (d2 <= cutoff2)
                        .then(|| (j as u32, to.area_m2 * (-d2 / (2.0 * sigma * sigma)).exp()))
                })
                .collect();
            let total: f64 = row.iter().map(|(_, w)| w).sum();
            for (_, w) in &mut row {
                *w /= total;
            }
            row
        })
        .collect()
}

impl FireField {
    /// A fully involved fire (every cell burning at full intensity, as after the preburn) with
    /// the given calibration. Both calibrations are validated.
    pub fn new(
        fire: &TestFire,
        model: FireModel,
        effect: AgentEffect,
    ) -> Result<FireField, FireError> {
        let mut f = FireField::cold(fire, model, effect)?;
        for i in 0..f.n_cells {
            f.set_burning(i, 1.0);
        }
        for i in 0..f.n_cells {
            f.burning_nbrs[i] = fire.neighbours(i).len() as u16;
        }
        Ok(f)
    }

    /// A fully involved fire with the default calibration of `agent` on the fire's class.
    pub fn with_agent(fire: &TestFire, agent: AgentKind) -> Result<FireField, FireError> {
        let mut f = FireField::new(
            fire,
            FireModel::for_class(fire.class()),
            AgentEffect::defaults(agent, fire.class()),
        )?;
        f.agent_kind = Some(agent);
        Ok(f)
    }

    /// A cold fire: every cell out, dry and at ambient temperature. Light cells with
    /// [`FireField::ignite`].
    pub fn cold(
        fire: &TestFire,
        model: FireModel,
        effect: AgentEffect,
    ) -> Result<FireField, FireError> {
        model.validate()?;
        effect.validate()?;
        let n = fire.cell_count();
        let ambient = model.ambient_k;
        let cloud = cloud_kernel(fire, &effect, Vector3::zeros());
        Ok(FireField {
            fire_label: fire.label(),
            n_cells: n,
            agent_kind: None,
            effect,
            time_s: 0.0,
            phase: vec![CellPhase::Out; n],
            fuel: vec![1.0; n],
            intensity: vec![0.0; n],
            agent_kg: vec![0.0; n],
            area_m2: fire.cells().iter().map(|c| c.area_m2).collect(),
            temp_k: vec![ambient; n],
            temp_time_s: vec![0.0; n],
            burning_nbrs: vec![0; n],
            active: Vec::new(),
            is_active: vec![false; n],
            active_sorted: true,
            burning: 0,
            reigniting: 0,
            ledger: AgentLedger::default(),
            deposits: 0,
            extinctions: 0,
            reignitions: 0,
            transitions: Vec::new(),
            cloud,
            residue_kg: vec![0.0; n],
            airborne: std::collections::VecDeque::new(),
            burned: vec![false; n],
            knocked: vec![false; n],
            model,
        })
    }

    /// Errors unless `fire` is the test fire this field was built for.
    pub fn check_fire(&self, fire: &TestFire) -> Result<(), FireError> {
        if fire.cell_count() != self.n_cells || fire.label() != self.fire_label {
            return Err(FireError::FireMismatch {
                field_fire: self.fire_label.clone(),
                fire: fire.label(),
            });
        }
        Ok(())
    }

    fn check_index(&self, i: usize) -> Result<(), FireError> {
        if i < self.n_cells {
            Ok(())
        } else {
            Err(FireError::CellIndex {
                index: i,
                count: self.n_cells,
            })
        }
    }

    /// The fire model in force.
    pub fn model(&self) -> &FireModel {
        &self.model
    }

    /// The agent effect in force.
    pub fn effect(&self) -> &AgentEffect {
        &self.effect
    }

    /// The agent, when the field was made with [`FireField::with_agent`].
    pub fn agent_kind(&self) -> Option<AgentKind> {
        self.agent_kind
    }

    /// Field time (s) since construction.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.n_cells
    }

    /// Number of burning cells.
    pub fn burning_count(&self) -> usize {
        self.burning
    }

    /// Number of cells whose re-ignition timer runs.
    pub fn reigniting_count(&self) -> usize {
        self.reigniting
    }

    /// Number of cells that are out (including re-igniting ones).
    pub fn out_count(&self) -> usize {
        self.n_cells - self.burning
    }

    /// Number of cells the step currently updates.
    pub fn active_count(&self) -> usize {
        self.active.len()
    }

    /// No cell burns and none is about to re-ignite.
    pub fn is_extinguished(&self) -> bool {
        self.burning == 0 && self.reigniting == 0
    }

    /// How many times a burning cell went out.
    pub fn extinctions(&self) -> u64 {
        self.extinctions
    }

    /// How many times an out cell burned again.
    pub fn reignitions(&self) -> u64 {
        self.reignitions
    }

    /// Fraction of the burning area that burns, weighted by intensity (0..1).
    pub fn involvement(&self) -> f64 {
        let total: f64 = self.area_m2.iter().sum();
        let burning: f64 = self
            .active
            .iter()
            .map(|&i| self.intensity[i as usize] * self.area_m2[i as usize])
            .sum();
        burning / total
    }

    /// The burning cells, ascending.
    pub fn burning_cells(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .active
            .iter()
            .map(|&i| i as usize)
            .filter(|&i| self.phase[i].is_burning())
            .collect();
        v.sort_unstable();
        v
    }

    /// Ground truth for flame counts: the burning cells grouped into clusters connected through
    /// [`TestFire::neighbours`], each with its area-weighted centroid. Clusters are ordered by
    /// their lowest cell index; cells inside a cluster ascend.
    pub fn burning_clusters(&self, fire: &TestFire) -> Result<Vec<FlameCluster>, FireError> {
        self.check_fire(fire)?;
        let burning = self.burning_cells();
        let mut seen = vec![false; self.n_cells];
        let mut clusters = Vec::new();
        let mut stack = Vec::new();
        for &seed in &burning {
            if seen[seed] {
                continue;
            }
            seen[seed] = true;
            stack.push(seed);
            let mut cells = Vec::new();
            while let Some(i) = stack.pop() {
                cells.push(i);
                for &j in fire.neighbours(i) {
                    let j = j as usize;
                    if !seen[j] && self.phase[j].is_burning() {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
            cells.sort_unstable();
            let area: f64 = cells.iter().map(|&i| self.area_m2[i]).sum();
            let centroid = cells.iter().fold(Vector3::zeros(), |acc, &i| {
                acc + fire.cells()[i].centre.coords * self.area_m2[i]
            }) / area;
            clusters.push(FlameCluster {
                cells,
                area_m2: area,
                centroid: Point3::from(centroid),
            });
        }
        Ok(clusters)
    }

    /// State of cell `i`. Panics if `i` is out of range (see [`FireField::try_cell`]).
    pub fn cell(&self, i: usize) -> CellView {
        CellView {
            phase: self.phase[i],
            intensity: self.intensity[i],
            fuel: self.fuel[i],
            agent_kg: self.agent_kg[i],
            agent_kg_m2: self.agent_kg[i] / self.area_m2[i],
            temperature_k: self.temperature_k(i),
        }
    }

    /// State of cell `i`, or an error naming the index.
    pub fn try_cell(&self, i: usize) -> Result<CellView, FireError> {
        self.check_index(i)?;
        Ok(self.cell(i))
    }

    /// Apparent temperature of cell `i` now (K). Inactive cells cool in closed form.
    pub fn temperature_k(&self, i: usize) -> f64 {
        if self.is_active[i] {
            self.temp_k[i]
        } else {
            self.lazy_temp(i)
        }
    }

    fn lazy_temp(&self, i: usize) -> f64 {
        let amb = self.model.ambient_k;
        let age = self.time_s - self.temp_time_s[i];
        amb + (self.temp_k[i] - amb) * (-age / self.model.cooling_time_s).exp()
    }

    /// The agent ledger so far.
    pub fn ledger(&self) -> AgentLedger {
        self.ledger
    }

    /// Agent now on the cells (kg), summed over every cell.
    pub fn agent_on_cells_kg(&self) -> f64 {
        self.agent_kg.iter().sum()
    }

    /// `discharged − (on cells + lost + decayed + airborne)` (kg): zero up to round-off.
    pub fn conservation_residual_kg(&self) -> f64 {
        let l = &self.ledger;
        l.discharged_kg
            - (self.agent_on_cells_kg() + l.lost_kg() + l.decayed_kg + self.airborne_kg())
    }

    /// Agent raised as a cloud that has not settled yet (kg).
    pub fn airborne_kg(&self) -> f64 {
        self.airborne.iter().map(|a| a.2).sum()
    }

    /// Where every kilogram discharged is now.
    pub fn fate(&self) -> AgentFate {
        let l = &self.ledger;
        AgentFate {
            discharged_kg: l.discharged_kg,
            reached_flames_kg: l.reached_flames_kg,
            on_fuel_kg: self.residue_kg.iter().sum(),
            structure_kg: l.lost_structure_kg,
            beside_kg: l.lost_ground_kg,
            out_of_range_kg: l.lost_range_kg,
            decayed_kg: l.residue_decayed_kg,
            airborne_kg: self.airborne_kg(),
        }
    }

    /// Share of the area that has burned whose flame the agent has knocked down at least once
    /// (0..1; 0 before anything burned).
    pub fn coverage(&self) -> f64 {
        let (mut burned, mut knocked) = (0.0, 0.0);
        for i in 0..self.n_cells {
            if self.burned[i] {
                burned += self.area_m2[i];
                if self.knocked[i] {
                    knocked += self.area_m2[i];
                }
            }
        }
        if burned > 0.0 {
            knocked / burned
        } else {
            0.0
        }
    }

    /// Lights cell `i` at full intensity (for scenarios with a few flames, and tests).
    pub fn ignite(&mut self, fire: &TestFire, i: usize) -> Result<(), FireError> {
        self.check_fire(fire)?;
        self.check_index(i)?;
        if self.phase[i].is_burning() {
            return Ok(());
        }
        if matches!(self.phase[i], CellPhase::Reigniting { .. }) {
            self.reigniting -= 1;
        }
        self.wake(i);
        self.set_burning(i, 1.0);
        self.transitions.clear();
        self.transitions.push((i as u32, true));
        self.apply_transitions(fire);
        Ok(())
    }

    /// Puts cell `i` out without agent (its temperature drops to `out_temp_k` at most).
    pub fn extinguish(&mut self, fire: &TestFire, i: usize) -> Result<(), FireError> {
        self.check_fire(fire)?;
        self.check_index(i)?;
        match self.phase[i] {
            CellPhase::Burning => {
                self.wake(i);
                self.set_out(i);
                self.transitions.clear();
                self.transitions.push((i as u32, false));
                self.apply_transitions(fire);
            }
            CellPhase::Reigniting { .. } => {
                self.reigniting -= 1;
                self.phase[i] = CellPhase::Out;
            }
            CellPhase::Out => {}
        }
        Ok(())
    }

    /// Puts `kg` of agent directly on cell `i`, booked as discharged (for tests and for
    /// agent delivered by other means than a [`Spray`](super::Spray)).
    pub fn apply_agent(&mut self, i: usize, kg: f64) -> Result<(), FireError> {
        self.check_index(i)?;
        check_min("agent mass (kg)", kg, 0.0, false, "a finite mass >= 0 kg")?;
        self.ledger.discharged_kg += kg;
        self.add_agent(i, kg);
        Ok(())
    }

    pub(crate) fn add_agent(&mut self, i: usize, kg: f64) {
        if !self.is_active[i] {
            self.wake(i);
        }
        self.agent_kg[i] += kg;
        if self.phase[i].is_burning() {
            self.ledger.reached_flames_kg += kg;
        } else {
            self.residue_kg[i] += kg;
        }
    }

    /// Books `kg` of agent striking cell `i`: the cloud share spread over the cells around
    /// it, the rest on the cell itself.
    /// Books `kg` of agent striking cell `i`: the cloud share raised into the air, to settle
    /// over the cells around it [`CLOUD_AIRBORNE_S`] later, the rest on the cell itself.
    pub(crate) fn strike(&mut self, i: usize, kg: f64) {
        let dispersed = kg * self.effect.cloud_fraction;
        if dispersed > 0.0 {
            let at = self.time_s + CLOUD_AIRBORNE_S;
            match self.airborne.back_mut() {
                // Strikes on one cell within a step settle together.
                Some(last) if last.1 == i as u32 && last.0 == at => last.2 += dispersed,
                _ => self.airborne.push_back((at, i as u32, dispersed)),
            }
        }
        self.add_agent(i, kg - dispersed);
    }

    /// Settles the clouds whose time has come (by the end of a step ending at `time_s`).
    fn settle_clouds(&mut self) {
        while let Some(&(at, i, kg)) = self.airborne.front() {
            if at > self.time_s + 1e-12 {
                break;
            }
            self.airborne.pop_front();
            // Taken out while it is read, so that the loop borrows no `self`.
            let cloud = std::mem::take(&mut self.cloud);
            let row = &cloud[i as usize];
            if row.is_empty() {
                // Carried by the wind beyond every cell of the fire.
                self.ledger.lost_ground_kg += kg;
            }
            for &(j, share) in row {
                self.add_agent(j as usize, kg * share);
            }
            self.cloud = cloud;
        }
    }

    /// The powder cloud carried by a wind of `wind_mps` (world, m/s) for
    /// [`CLOUD_AIRBORNE_S`] before it settles.
    pub fn blow_cloud(&mut self, fire: &TestFire, wind_mps: Vector3<f64>) {
        self.cloud = cloud_kernel(fire, &self.effect, wind_mps * CLOUD_AIRBORNE_S);
    }

    /// Each burning cell's fuel intensity at the attack (the pre-burn leaves a fire unevenly
    /// involved): `fuel[i]` in (0, 1] for cell i, its flame temperature with it.
    pub fn set_preburn_fuel(&mut self, fuel: &[f64]) {
        for (i, &f) in fuel.iter().enumerate().take(self.n_cells) {
            if !self.phase[i].is_burning() {
                continue;
            }
            let m = &self.model;
            let rho = self.agent_kg[i] / self.area_m2[i];
            self.fuel[i] = f;
            self.intensity[i] = f * (1.0 - rho / self.effect.extinguish_kg_m2).max(0.0);
            self.temp_k[i] = m.ambient_k + self.intensity[i] * (m.flame_temp_k - m.ambient_k);
        }
    }

    pub(crate) fn ledger_mut(&mut self) -> &mut AgentLedger {
        &mut self.ledger
    }

    /// Index of the next deposition call (rotates the spray's ray pattern).
    pub(crate) fn next_deposit_index(&mut self) -> u64 {
        let k = self.deposits;
        self.deposits += 1;
        k
    }

    fn set_burning(&mut self, i: usize, fuel: f64) {
        let m = &self.model;
        let rho = self.agent_kg[i] / self.area_m2[i];
        self.phase[i] = CellPhase::Burning;
        self.burned[i] = true;
        self.fuel[i] = fuel;
        self.intensity[i] = fuel * (1.0 - rho / self.effect.extinguish_kg_m2).max(0.0);
        let flame = m.ambient_k + self.intensity[i] * (m.flame_temp_k - m.ambient_k);
        self.temp_k[i] = self.temp_k[i].max(flame);
        self.burning += 1;
        if !self.is_active[i] {
            self.wake(i);
        }
    }

    fn set_out(&mut self, i: usize) {
        self.phase[i] = CellPhase::Out;
        self.intensity[i] = 0.0;
        self.temp_k[i] = self.temp_k[i].min(self.model.out_temp_k);
        self.burning -= 1;
    }

    /// Adds an inactive cell to the active list, bringing its temperature up to date.
    fn wake(&mut self, i: usize) {
        if self.is_active[i] {
            return;
        }
        self.temp_k[i] = self.lazy_temp(i);
        self.is_active[i] = true;
        self.active.push(i as u32);
        self.active_sorted = false;
    }

    /// Exponential loss of agent on cell `i` at rate `k` (1/s) over `dt`, with drying below
    /// the model's dry density; booked as decayed.
    fn decay(&mut self, i: usize, k: f64, dt: f64) {
        let m = self.agent_kg[i];
        if m <= 0.0 {
            return;
        }
        let mut rem = m * (-k * dt).exp();
        if rem / self.area_m2[i] < self.model.dry_kg_m2 {
            rem = 0.0;
        }
        self.ledger.decayed_kg += m - rem;
        // Both parts of the cell's agent go in proportion.
        let residue = self.residue_kg[i];
        let kept = if m > 0.0 { rem / m } else { 0.0 };
        self.residue_kg[i] = residue * kept;
        self.ledger.residue_decayed_kg += residue - residue * kept;
        self.agent_kg[i] = rem;
    }

    /// Advances the field by `dt` seconds: agent decay, knockdown and extinction of burning
    /// cells, fuel regrowth, cooling, re-ignition timers, and neighbour bookkeeping. Cell
    /// updates see the neighbours' phases at the start of the step (order independent).
    pub fn step(&mut self, fire: &TestFire, dt: f64) -> Result<(), FireError> {
        self.check_fire(fire)?;
        check_min("dt (s)", dt, 0.0, false, "a finite time step >= 0 s")?;
        if dt == 0.0 {
            return Ok(());
        }
        self.time_s += dt;
        self.settle_clouds();
        if !self.active_sorted {
            self.active.sort_unstable();
            self.active_sorted = true;
        }
        let model = self.model.clone();
        let eff = self.effect.clone();
        let amb = model.ambient_k;
        let grow = -(-dt / model.regrowth_time_s).exp_m1();
        let active = std::mem::take(&mut self.active);
        let mut keep = Vec::with_capacity(active.len());
        self.transitions.clear();
        for &iu in &active {
            let i = iu as usize;
            let area = self.area_m2[i];
            match self.phase[i] {
                CellPhase::Burning => {
                    let k = eff.decay_per_s + eff.consumption_per_s * self.intensity[i];
                    self.decay(i, k, dt);
                    self.fuel[i] += (1.0 - self.fuel[i]) * grow;
                    let rho = self.agent_kg[i] / area;
                    if rho >= eff.extinguish_kg_m2 {
                        self.set_out(i);
                        self.knocked[i] = true;
                        self.extinctions += 1;
                        self.transitions.push((iu, false));
                    } else {
                        self.intensity[i] = self.fuel[i] * (1.0 - rho / eff.extinguish_kg_m2);
                        self.temp_k[i] = amb + self.intensity[i] * (model.flame_temp_k - amb);
                    }
                    keep.push(iu);
                }
                CellPhase::Out | CellPhase::Reigniting { .. } => {
                    self.decay(i, eff.decay_per_s, dt);
                    let rho = self.agent_kg[i] / area;
                    let rate = 1.0 / model.cooling_time_s + eff.cooling_per_kg_m2_s * rho;
                    self.temp_k[i] = amb + (self.temp_k[i] - amb) * (-rate * dt).exp();
                    let driven = self.burning_nbrs[i] > 0 || self.temp_k[i] > model.reignite_temp_k;
                    if driven && rho < eff.hold_kg_m2 {
                        let remaining = match self.phase[i] {
                            CellPhase::Reigniting { remaining_s } => remaining_s - dt,
                            _ => {
                                // The conditions held during this step already.
                                self.reigniting += 1;
                                model.reignite_delay_s - dt
                            }
                        };
                        // Flames return at the step nearest to the end of the delay.
                        if remaining < 0.5 * dt {
                            self.reigniting -= 1;
                            self.set_burning(i, model.reignite_intensity);
                            self.reignitions += 1;
                            self.transitions.push((iu, true));
                        } else {
                            self.phase[i] = CellPhase::Reigniting {
                                remaining_s: remaining,
                            };
                        }
                        keep.push(iu);
                    } else {
                        if matches!(self.phase[i], CellPhase::Reigniting { .. }) {
                            self.reigniting -= 1;
                            self.phase[i] = CellPhase::Out;
                        }
                        if self.agent_kg[i] == 0.0 && !driven {
                            // Out, dry and too cool to re-ignite by itself: nothing changes
                            // until agent lands or a neighbour ignites.
                            self.is_active[i] = false;
                            self.temp_time_s[i] = self.time_s;
                        } else {
                            keep.push(iu);
                        }
                    }
                }
            }
        }
        self.active = keep;
        self.apply_transitions(fire);
        Ok(())
    }

    /// Updates neighbour counts for the phase changes in `self.transitions` and wakes out
    /// neighbours of cells that started burning.
    fn apply_transitions(&mut self, fire: &TestFire) {
        let transitions = std::mem::take(&mut self.transitions);
        for &(i, now_burning) in &transitions {
            for &j in fire.neighbours(i as usize) {
                let j = j as usize;
                if now_burning {
                    self.burning_nbrs[j] += 1;
                    if !self.is_active[j] {
                        self.wake(j);
                    }
                } else {
                    self.burning_nbrs[j] -= 1;
                }
            }
        }
        self.transitions = transitions;
        self.transitions.clear();
    }

    /// Runs the field without spray for `duration_s` in steps of `dt` (the EN 3 hold after
    /// extinction; pass `self.model().hold_s` for the calibrated one) and stops early at the
    /// first cell that burns, or when nothing is active any more (nothing can change then).
    pub fn hold(
        &mut self,
        fire: &TestFire,
        duration_s: f64,
        dt: f64,
    ) -> Result<HoldOutcome, FireError> {
        check_min(
            "hold duration (s)",
            duration_s,
            0.0,
            false,
            "a finite time >= 0 s",
        )?;
        check_min("dt (s)", dt, 0.0, true, "a finite time step > 0 s")?;
        let end = self.time_s + duration_s;
        if self.burning > 0 {
            return Ok(HoldOutcome {
                reignited_at_s: Some(self.time_s),
                end_s: self.time_s,
            });
        }
        while self.time_s < end - 1e-12 {
            if self.active.is_empty() && self.airborne.is_empty() {
                self.time_s = end;
                break;
            }
            let h = dt.min(end - self.time_s);
            self.step(fire, h)?;
            if self.burning > 0 {
                return Ok(HoldOutcome {
                    reignited_at_s: Some(self.time_s),
                    end_s: self.time_s,
                });
            }
        }
        Ok(HoldOutcome {
            reignited_at_s: None,
            end_s: self.time_s,
        })
    }
}
