//! Collection: the expert's trajectories (round 0) and DAgger's rounds, walked in parallel and
//! committed to the store in batches.

use super::*;

/// How a collection walks its episodes: the expert alone (`policy` none, beta 1) or DAgger's
/// mix, and what its progress reports say.
pub(super) struct Walk<'a> {
    pub(super) worlds: &'a BTreeMap<String, Arc<World>>,
    pub(super) policy: Option<&'a Model>,
    pub(super) round: u32,
    pub(super) beta: f64,
    pub(super) stage: Stage,
    /// The episodes of the whole collection, those already stored included.
    pub(super) total: usize,
}

impl Run {
    /// Every round the state calls collected is whole in the store (a store that lost
    /// trajectories, or another run's store, is an error, never trained on).
    pub(super) fn check_store_complete(&self) -> Result<(), ProtocolError> {
        let keys: std::collections::BTreeSet<(u32, u64)> = self.store.keys()?.into_iter().collect();
        // A dagger run's round 0 is imported whole (`--store-from`) or absent; an import cut
        // short must be finished before anything trains on it.
        if self.cfg.protocol.regime == Regime::Dagger && keys.iter().any(|k| k.0 == 0) {
            let missing = self.missing_of_round(&keys, 0);
            if missing > 0 && self.opts.store_from.is_none() {
                return Err(ProtocolError::Store {
                    path: self.store.path().to_path_buf(),
                    problem: format!(
                        "the teacher-forcing trajectories were being imported ({missing} still missing): re-run with the same --store-from"
                    ),
                });
            }
        }
        let first = u32::from(self.opts.start_checkpoint.is_some());
        for round in first..self.state.collected {
            let missing = self.missing_of_round(&keys, round);
            if missing > 0 {
                return Err(ProtocolError::Store {
                    path: self.store.path().to_path_buf(),
                    problem: format!(
                        "round {round} was collected, but {missing} of its trajectories are not in the store"
                    ),
                });
            }
        }
        Ok(())
    }

    /// How many of `round`'s episodes have no trajectory among `keys` (the store's).
    pub(super) fn missing_of_round(
        &self,
        keys: &std::collections::BTreeSet<TrajKey>,
        round: u32,
    ) -> usize {
        self.round_specs(round)
            .into_iter()
            .filter(|s| !keys.contains(&(round, s.episode_id)))
            .count()
    }

    pub(super) fn beta(&self, round: u32) -> f64 {
        if round == 0 {
            1.0
        } else {
            self.cfg.protocol.dagger_beta.powi(round as i32)
        }
    }

    pub(super) fn round_over(&self) -> bool {
        let p = &self.cfg.protocol;
        let s = &self.state;
        if s.round == 0 {
            s.epochs_in_round >= p.max_epochs || s.since_best >= p.patience
        } else {
            s.epochs_in_round >= p.dagger_epochs
        }
    }

    /// The episodes of `round`: every training episode for teacher forcing, a seeded draw of
    /// `dagger_episodes` of them for a DAgger round.
    pub(super) fn round_specs(&self, round: u32) -> Vec<&EpisodeSpec> {
        let all: Vec<&EpisodeSpec> = self.train_specs.iter().collect();
        match (round, self.cfg.protocol.dagger_episodes) {
            (0, _) | (_, None) => all,
            (r, Some(n)) => seeded_subset(all.len(), n, self.cfg.seed, 0xda99_0000 + u64::from(r))
                .into_iter()
                .map(|i| all[i])
                .collect(),
        }
    }

    pub(super) fn collect_round(
        &self,
        round: u32,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(), ProtocolError> {
        let specs = self.round_specs(round);
        let have: std::collections::BTreeSet<u64> = self
            .store
            .keys()?
            .into_iter()
            .filter(|k| k.0 == round)
            .map(|k| k.1)
            .collect();
        let pending: Vec<&EpisodeSpec> = specs
            .iter()
            .copied()
            .filter(|s| !have.contains(&s.episode_id))
            .collect();
        let total = specs.len();
        let stage = Stage::Collect { round };
        progress(Progress {
            stage,
            done: total - pending.len(),
            total,
            loss: None,
        });
        if pending.is_empty() {
            return Ok(());
        }
        let worlds = load_worlds(&pending, &self.scenes_dir, &self.env)?;
        let policy = if round == 0 {
            None
        } else {
            let last = self.state.last.as_ref().ok_or(ProtocolError::Options {
                field: "state",
                problem: "a DAgger round without a checkpoint".into(),
            })?;
            Some(load_checkpoint(&self.dir.join(last).join("checkpoint.safetensors"))?.0)
        };
        let beta = self.beta(round);
        let started = Instant::now();
        let walk = Walk {
            worlds: &worlds,
            policy: policy.as_ref(),
            round,
            beta,
            stage,
            total,
        };
        let steps = self.collect_into(&self.store, &pending, &walk, progress)?;
        let seconds = started.elapsed().as_secs_f64();
        let stats = self.store.stats()?;
        self.scalars(
            round as usize,
            &[
                (
                    "throughput/collect_episodes_per_s",
                    pending.len() as f64 / seconds.max(1e-9),
                ),
                (
                    "throughput/collect_steps_per_s",
                    steps as f64 / seconds.max(1e-9),
                ),
                ("store/bytes_per_step", stats.bytes_per_step()),
                ("store/trajectories", stats.trajectories as f64),
            ],
        )?;
        self.log(serde_json::json!({
            "event": "collect", "round": round, "beta": beta, "episodes": pending.len(),
            "steps": steps, "seconds": seconds,
            "episodes_per_s": pending.len() as f64 / seconds.max(1e-9),
            "store": stats, "bytes_per_step": stats.bytes_per_step(),
        }))
    }

    /// Walks `pending` as `walk` says, in parallel, committing [`COMMIT_EVERY`] trajectories
    /// at a time into `store`; returns the steps collected.
    pub(super) fn collect_into(
        &self,
        store: &FeatureStore,
        pending: &[&EpisodeSpec],
        walk: &Walk,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<usize, ProtocolError> {
        let done = AtomicUsize::new(walk.total - pending.len());
        let mut steps = 0;
        for chunk in pending.chunks(COMMIT_EVERY) {
            let trajectories = chunk
                .par_iter()
                .map(|spec| {
                    let t =
                        self.collect_one(spec, walk.worlds, walk.policy, walk.round, walk.beta)?;
                    progress(Progress {
                        stage: walk.stage,
                        done: done.fetch_add(1, Ordering::SeqCst) + 1,
                        total: walk.total,
                        loss: None,
                    });
                    Ok(t)
                })
                .collect::<Result<Vec<Trajectory>, ProtocolError>>()?;
            steps += trajectories.iter().map(|t| t.data.steps()).sum::<usize>();
            store.put_all(&trajectories)?;
        }
        Ok(steps)
    }

    pub(super) fn collect_one(
        &self,
        spec: &EpisodeSpec,
        worlds: &BTreeMap<String, Arc<World>>,
        policy: Option<&Model>,
        round: u32,
        beta: f64,
    ) -> Result<Trajectory, ProtocolError> {
        let world = worlds
            .get(&spec.scene_id)
            .ok_or_else(|| ProtocolError::Benchmark {
                path: self.scenes_dir.clone(),
                problem: format!(
                    "scene {} of episode {} not loaded",
                    spec.scene_id, spec.episode_id
                ),
            })?;
        let data = match policy {
            None => collect_episode(
                world,
                &self.env,
                spec,
                &self.cfg.model,
                &self.map,
                &self.backbones,
            )?,
            Some(model) => {
                let mut rng = Rng::derive(
                    self.cfg.seed ^ (u64::from(round) << 48),
                    0xda99_e700 ^ spec.episode_id,
                );
                crate::collect_dagger_episode(
                    world,
                    &self.env,
                    spec,
                    model,
                    &self.map,
                    &self.backbones,
                    beta,
                    &mut rng,
                )?
            }
        };
        Ok(Trajectory {
            episode_id: spec.episode_id,
            round,
            beta: beta as f32,
            data,
        })
    }
}
