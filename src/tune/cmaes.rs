//! CMA-ES (Hansen's (μ/μw, λ) evolution strategy with rank-one and rank-μ covariance
//! updates and cumulative step-size adaptation), as an ask/tell pair over the unit cube
//! [0, 1]ⁿ. The tuner ranks each generation itself (feasibility first, Deb's rules) and
//! tells only the order, so the strategy never sees a penalty scale.
//!
//! Written here rather than taken from the `cmaes` crate: that crate owns the loop and
//! calls the objective one individual at a time (no ask/tell), runs its parallel mode on
//! rayon's global pool, and brings a second nalgebra, rand 0.8 and statrs into the build.
//! With ask/tell the tuner can run a generation on its own threads, stop between runs
//! on Ctrl-C, and replay a history on `--resume`; every random number comes from one
//! seeded ChaCha stream drawn in a fixed order, so `--jobs` cannot change a result.

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The default population for `n` dimensions: 4 + ⌊3 ln n⌋.
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize
}

/// The strategy's state.
#[derive(Debug, Clone)]
pub struct Cmaes {
    n: usize,
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    pc: DVector<f64>,
    ps: DVector<f64>,
    generation: usize,
    rng: ChaCha8Rng,
    /// The last generation asked for, in the unit cube.
    asked: Vec<DVector<f64>>,
}

/// Reflects `x` into [0, 1] (mirror boundaries keep the distribution's shape near a bound).
fn mirror(x: f64) -> f64 {
    if !x.is_finite() {
        return 0.5;
    }
    let m = x.rem_euclid(2.0);
    if m > 1.0 { 2.0 - m } else { m }
}

impl Cmaes {
    /// A strategy at `mean` (in [0, 1]ⁿ) with step size `sigma`, `lambda` candidates a
    /// generation, drawing from `seed`.
    pub fn new(mean: &[f64], sigma: f64, lambda: usize, seed: u64) -> Cmaes {
        let n = mean.len();
        let nf = n as f64;
        let lambda = lambda.max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Cmaes {
            n,
            lambda,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean: DVector::from_iterator(n, mean.iter().map(|&x| x.clamp(0.0, 1.0))),
            sigma,
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            generation: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            asked: Vec::new(),
        }
    }

    pub fn lambda(&self) -> usize {
        self.lambda
    }

    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    pub fn generation(&self) -> usize {
        self.generation
    }

    pub fn mean(&self) -> Vec<f64> {
        self.mean.iter().copied().collect()
    }

    /// The next generation: `lambda` points of the unit cube.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        let n = self.n;
        let scaled = &self.b * DMatrix::from_diagonal(&self.d);
        self.asked = (0..self.lambda)
            .map(|_| {
                let z =
                    DVector::from_iterator(n, (0..n).map(|_| StandardNormal.sample(&mut self.rng)));
                let x = &self.mean + self.sigma * (&scaled * z);
                x.map(mirror)
            })
            .collect();
        self.asked
            .iter()
            .map(|x| x.iter().copied().collect())
            .collect()
    }

    /// Updates the distribution from the last generation's order, best first (indices
    /// into what [`Self::ask`] returned; all of them, or at least the best half).
    pub fn tell(&mut self, order: &[usize]) {
        let n = self.n as f64;
        let old = self.mean.clone();
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(self.weights.len())
            .filter_map(|&i| self.asked.get(i))
            .map(|x| (x - &old) / self.sigma)
            .collect();
        if ys.len() < self.weights.len() {
            return;
        }
        let mut step = DVector::zeros(self.n);
        for (w, y) in self.weights.iter().zip(&ys) {
            step += *w * y;
        }
        self.mean = (&old + self.sigma * &step).map(|x| x.clamp(0.0, 1.0));
        // C^(-1/2) · step
        let inv_d = self.d.map(|x| 1.0 / x.max(1e-300));
        let c_inv_sqrt_step = &self.b * DMatrix::from_diagonal(&inv_d) * self.b.transpose() * &step;
        self.ps = (1.0 - self.cs) * &self.ps
            + (self.cs * (2.0 - self.cs) * self.mueff).sqrt() * c_inv_sqrt_step;
        self.generation += 1;
        let ps_norm = self.ps.norm();
        let decay = (1.0 - (1.0 - self.cs).powi(2 * self.generation as i32)).sqrt();
        let hsig = ps_norm / decay / self.chi_n < 1.4 + 2.0 / (n + 1.0);
        let h = if hsig { 1.0 } else { 0.0 };
        self.pc = (1.0 - self.cc) * &self.pc
            + h * (self.cc * (2.0 - self.cc) * self.mueff).sqrt() * &step;
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, y) in self.weights.iter().zip(&ys) {
            rank_mu += *w * (y * y.transpose());
        }
        let delta = (1.0 - h) * self.cc * (2.0 - self.cc);
        self.c = (1.0 - self.c1 - self.cmu) * &self.c
            + self.c1 * (&self.pc * self.pc.transpose() + delta * &self.c)
            + self.cmu * rank_mu;
        self.sigma *= ((self.cs / self.damps) * (ps_norm / self.chi_n - 1.0))
            .min(1.0)
            .exp();
        self.sigma = self.sigma.clamp(1e-12, 1.0);
        self.decompose();
    }

    fn decompose(&mut self) {
        // Symmetrise against rounding, then C = B D² Bᵀ.
        let c = (&self.c + self.c.transpose()) * 0.5;
        let eig = c.clone().symmetric_eigen();
        self.c = c;
        self.b = eig.eigenvectors;
        self.d = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| (v - 0.3).powi(2)).sum()
    }

    fn minimise(seed: u64) -> (f64, usize) {
        let mut es = Cmaes::new(&[0.8; 6], 0.3, default_population(6), seed);
        let mut best = f64::INFINITY;
        let mut evals = 0;
        for _ in 0..120 {
            let pop = es.ask();
            let f: Vec<f64> = pop.iter().map(|x| sphere(x)).collect();
            evals += f.len();
            let mut order: Vec<usize> = (0..f.len()).collect();
            order.sort_by(|&a, &b| f[a].total_cmp(&f[b]));
            best = best.min(f[order[0]]);
            es.tell(&order);
        }
        (best, evals)
    }

    #[test]
    fn it_finds_the_minimum_of_a_shifted_sphere_and_repeats_with_its_seed() {
        let (best, evals) = minimise(1);
        assert!(best < 1e-8, "best {best} after {evals}");
        assert_eq!(minimise(1), (best, evals), "same seed, same result");
        assert_ne!(minimise(2).0, best, "another seed, another path");
    }

    #[test]
    fn candidates_stay_in_the_unit_cube() {
        let mut es = Cmaes::new(&[0.0, 1.0], 2.0, 50, 3);
        for x in es.ask() {
            assert!(x.iter().all(|v| (0.0..=1.0).contains(v)), "{x:?}");
        }
        assert_eq!(mirror(1.25), 0.75);
        assert_eq!(mirror(-0.25), 0.25);
    }
}
