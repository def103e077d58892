//! Exact Euclidean distance transform with the nearest site (Felzenszwalb and Huttenlocher,
//! "Distance Transforms of Sampled Functions", 2012): a column pass, then a lower envelope of
//! parabolas per row. Linear in the number of cells.

/// Marks a cell with no site anywhere on the grid.
pub(crate) const NO_SITE: u32 = u32::MAX;

/// For every cell, the nearest site cell by centre distance and that distance squared (in
/// cells squared; infinite when there is no site).
#[derive(Debug)]
pub(crate) struct NearestSites {
    pub site: Vec<u32>,
    pub dist2_cells: Vec<f32>,
}

/// The distance transform of `is_site` on an `nx` x `nz` row-major grid.
pub(crate) fn nearest_sites(nx: usize, nz: usize, is_site: &[bool]) -> NearestSites {
    let (col_row, col_d2) = column_pass(nx, nz, is_site);
    let mut site = vec![NO_SITE; nx * nz];
    let mut dist2 = vec![f32::INFINITY; nx * nz];
    let mut env = Envelope::with_capacity(nx);
    for j in 0..nz {
        let row = j * nx..(j + 1) * nx;
        env.build(&col_d2[row.clone()]);
        for (i, (out_site, out_d2)) in site[row.clone()]
            .iter_mut()
            .zip(&mut dist2[row.clone()])
            .enumerate()
        {
            if let Some((k, d2)) = env.query(i, &col_d2[row.clone()]) {
                *out_site = (col_row[j * nx + k] as usize * nx + k) as u32;
                *out_d2 = d2 as f32;
            }
        }
    }
    NearestSites {
        site,
        dist2_cells: dist2,
    }
}

/// Per cell: the nearest site's row within the same column and the squared distance to it.
fn column_pass(nx: usize, nz: usize, is_site: &[bool]) -> (Vec<u32>, Vec<f64>) {
    let mut row = vec![NO_SITE; nx * nz];
    let mut d2 = vec![f64::INFINITY; nx * nz];
    for i in 0..nx {
        let mut last: Option<usize> = None;
        for j in 0..nz {
            if is_site[j * nx + i] {
                last = Some(j);
            }
            if let Some(l) = last {
                row[j * nx + i] = l as u32;
                d2[j * nx + i] = ((j - l) * (j - l)) as f64;
            }
        }
        let mut next: Option<usize> = None;
        for j in (0..nz).rev() {
            if is_site[j * nx + i] {
                next = Some(j);
            }
            if let Some(n) = next {
                let d = ((n - j) * (n - j)) as f64;
                if d < d2[j * nx + i] {
                    row[j * nx + i] = n as u32;
                    d2[j * nx + i] = d;
                }
            }
        }
    }
    (row, d2)
}

/// The lower envelope of the parabolas `f[k] + (x - k)^2` over the finite `f[k]`.
struct Envelope {
    vertex: Vec<usize>,
    /// `bound[m]` is where parabola `vertex[m]` starts being the lowest.
    bound: Vec<f64>,
    cursor: usize,
}

impl Envelope {
    fn with_capacity(n: usize) -> Envelope {
        Envelope {
            vertex: Vec::with_capacity(n),
            bound: Vec::with_capacity(n + 1),
            cursor: 0,
        }
    }

    fn build(&mut self, f: &[f64]) {
        self.vertex.clear();
        self.bound.clear();
        self.cursor = 0;
        for (q, &fq) in f.iter().enumerate() {
            if fq.is_finite() {
                self.push(q, fq, f);
            }
        }
    }

    fn push(&mut self, q: usize, fq: f64, f: &[f64]) {
        loop {
            let Some(&v) = self.vertex.last() else {
                self.vertex.push(q);
                self.bound.push(f64::NEG_INFINITY);
                return;
            };
            let (qf, vf) = (q as f64, v as f64);
            let s = ((fq + qf * qf) - (f[v] + vf * vf)) / (2.0 * (qf - vf));
            if s <= *self.bound.last().unwrap_or(&f64::NEG_INFINITY) {
                self.vertex.pop();
                self.bound.pop();
            } else {
                self.vertex.push(q);
                self.bound.push(s);
                return;
            }
        }
    }

    /// The lowest parabola at `x` and its value; queries must come in increasing `x`.
    fn query(&mut self, x: usize, f: &[f64]) -> Option<(usize, f64)> {
        if self.vertex.is_empty() {
            return None;
        }
        let xf = x as f64;
        while self.cursor + 1 < self.vertex.len() && self.bound[self.cursor + 1] < xf {
            self.cursor += 1;
        }
        let k = self.vertex[self.cursor];
        let dx = xf - k as f64;
        Some((k, f[k] + dx * dx))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sasra_scene::Rng;

    fn brute(nx: usize, nz: usize, is_site: &[bool], idx: usize) -> f32 {
        let (i, j) = ((idx % nx) as i64, (idx / nx) as i64);
        (0..nx * nz)
            .filter(|k| is_site[*k])
            .map(|k| {
                let (a, b) = ((k % nx) as i64, (k / nx) as i64);
                ((a - i).pow(2) + (b - j).pow(2)) as f32
            })
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn matches_brute_force() {
        let mut rng = Rng::new(11);
        for trial in 0..30 {
            let (nx, nz) = (1 + rng.range_usize(0, 23), 1 + rng.range_usize(0, 17));
            let density = [0.01, 0.05, 0.3, 0.8][trial % 4];
            let sites: Vec<bool> = (0..nx * nz).map(|_| rng.chance(density)).collect();
            let t = nearest_sites(nx, nz, &sites);
            for idx in 0..nx * nz {
                let want = brute(nx, nz, &sites, idx);
                assert_eq!(t.dist2_cells[idx], want, "trial {trial} cell {idx}");
                if want.is_finite() {
                    let s = t.site[idx] as usize;
                    assert!(sites[s]);
                    let (a, b) = ((s % nx) as f32, (s / nx) as f32);
                    let (i, j) = ((idx % nx) as f32, (idx / nx) as f32);
                    assert_eq!((a - i).powi(2) + (b - j).powi(2), want);
                } else {
                    assert_eq!(t.site[idx], NO_SITE);
                }
            }
        }
    }
}
