//! A run's identity: what its trajectories depend on, opening a run directory (checking its
//! configuration, resuming its state) and taking another run's store or starting checkpoint.

use super::*;

/// What a teacher-forcing trajectory depends on besides the benchmark, the episodes, the seed
/// and the frozen encoders: the cameras and limits the expert walks under, the map the agent
/// keeps (none for models without one), the step cap, and the encoders' kind and widths. Two
/// runs with the same identity record the same bytes, whatever their models' other fields.
///
/// # Errors
/// A map config that does not fit the model.
pub fn observation_identity(
    model: &ModelConfig,
    map: &MapConfig,
    env: &EnvConfig,
) -> Result<serde_json::Value, ProtocolError> {
    let map = if model.uses_map() {
        Some(map_config_for(model, map)?)
    } else {
        None
    };
    Ok(serde_json::json!({
        "env": env_config_for(model, env),
        "map": map,
        "max_steps": model.max_steps,
        "backbone": model.backbone,
        "rgb_channels": model.rgb_channels,
        "depth_channels": model.depth_channels,
    }))
}

/// A store's identity with its model, map and environment replaced by what its teacher-forcing
/// trajectories depend on ([`observation_identity`]), and without the DAgger settings or the
/// training subset's size (an episode's trajectory does not depend on which others are drawn).
fn store_view(
    identity: &serde_json::Value,
    path: &Path,
) -> Result<serde_json::Value, ProtocolError> {
    fn field<T: for<'de> Deserialize<'de>>(
        v: &serde_json::Value,
        name: &str,
        path: &Path,
    ) -> Result<T, ProtocolError> {
        serde_json::from_value(v.get(name).cloned().unwrap_or_default()).map_err(|e| {
            ProtocolError::Store {
                path: path.to_path_buf(),
                problem: format!("identity field `{name}`: {e}"),
            }
        })
    }
    let model: ModelConfig = field(identity, "model", path)?;
    let map: MapConfig = field(identity, "map", path)?;
    let env: EnvConfig = field(identity, "env", path)?;
    let mut view = identity.clone();
    if let Some(obj) = view.as_object_mut() {
        // Round 0 is the expert's alone: it depends on no starting checkpoint.
        for k in [
            "model",
            "map",
            "env",
            "train_episodes",
            "dagger_episodes",
            "dagger_beta",
            "start_checkpoint",
        ] {
            obj.remove(k);
        }
        obj.insert(
            "observations".into(),
            observation_identity(&model, &map, &env)?,
        );
    }
    Ok(view)
}

impl Run {
    pub(super) fn open(opts: &RunOptions) -> Result<Run, ProtocolError> {
        opts.protocol.validate()?;
        opts.model.validate()?;
        if opts.protocol.regime == Regime::Dagger && opts.start_checkpoint.is_none() {
            return Err(ProtocolError::Options {
                field: "from",
                problem: "the dagger regime starts from a checkpoint (--from)".into(),
            });
        }
        if opts.protocol.regime != Regime::Dagger && opts.start_checkpoint.is_some() {
            return Err(ProtocolError::Options {
                field: "from",
                problem: "a starting checkpoint needs --regime dagger".into(),
            });
        }
        let bench = &opts.bench_dir;
        let split = |name: &str| bench.join(name).join(format!("{name}.json.gz"));
        let (train_file, val_file) = (split("train"), split("val_seen"));
        let scenes_dir = bench.join("scenes");
        for (file, what) in [(&train_file, "train"), (&val_file, "val_seen")] {
            for f in [file.clone(), sasra_data::ground_truth_path(file)] {
                if !f.is_file() {
                    return Err(ProtocolError::Benchmark {
                        path: bench.clone(),
                        problem: format!(
                            "no {} (a benchmark directory holds train/, val_seen/ and scenes/; the {what} split is missing)",
                            f.display()
                        ),
                    });
                }
            }
        }
        if !scenes_dir.is_dir() {
            return Err(ProtocolError::Benchmark {
                path: bench.clone(),
                problem: format!("no scenes directory {}", scenes_dir.display()),
            });
        }
        let hash = |p: &Path| -> Result<String, ProtocolError> { Ok(file_digest(p)?) };
        let benchmark = BenchIdentity {
            train: hash(&train_file)?,
            train_gt: hash(&sasra_data::ground_truth_path(&train_file))?,
            val_seen: hash(&val_file)?,
            val_seen_gt: hash(&sasra_data::ground_truth_path(&val_file))?,
        };
        let dir = opts.out_dir.clone();
        std::fs::create_dir_all(dir.join(CHECKPOINTS_DIR)).map_err(io(&dir))?;

        let mut model_cfg = opts.model.clone();
        model_cfg.freeze_word_embeddings |= opts.word_embeddings.is_some();
        let backbones_file = dir.join(BACKBONES);
        let source = opts.backbones.clone().or_else(|| {
            let beside = opts.start_checkpoint.as_ref()?.with_file_name(BACKBONES);
            beside.is_file().then_some(beside)
        });
        let backbones = if backbones_file.is_file() {
            if let Some(src) = &source {
                if hash(src)? != hash(&backbones_file)? {
                    return Err(ProtocolError::Options {
                        field: "backbones",
                        problem: format!(
                            "{} are not the encoders this run was made with ({}); use another --out",
                            src.display(),
                            backbones_file.display()
                        ),
                    });
                }
            }
            Backbones::new(&model_cfg, &backend::cpu(), opts.seed)?.load(&backbones_file)?
        } else if let Some(src) = &source {
            // The encoders must fit the model before anything is written.
            let b = Backbones::new(&model_cfg, &backend::cpu(), opts.seed)?.load(src)?;
            let bytes = std::fs::read(src).map_err(io(src))?;
            write_atomic(&backbones_file, &bytes)?;
            b
        } else {
            let b = Backbones::new(&model_cfg, &backend::cpu(), opts.seed)?;
            b.save(&backbones_file)?;
            b
        };
        let run_file = dir.join(RUN_FILE);
        let stored = match run_file.is_file() {
            true => Some(read_json::<serde_json::Value>(&run_file)?),
            false => None,
        };
        let recorded_shards = stored
            .as_ref()
            .and_then(|v| v.get("shards")?.as_u64())
            .map(|n| n as usize);
        let cfg = RunConfig {
            model: model_cfg,
            map: opts.map.clone(),
            env: opts.env.clone(),
            protocol: opts.protocol.clone(),
            seed: opts.seed,
            benchmark,
            backbones: hash(&backbones_file)?,
            word_embeddings: opts.word_embeddings.as_deref().map(hash).transpose()?,
            start_checkpoint: opts.start_checkpoint.as_deref().map(hash).transpose()?,
            shards: opts
                .shards
                .or(recorded_shards)
                .unwrap_or_else(sasra_model::train::default_shards),
        };
        if cfg.shards == 0 {
            return Err(ProtocolError::Options {
                field: "shards",
                problem: "must be at least 1".into(),
            });
        }
        let cfg_json = to_json(&cfg);
        match &stored {
            Some(stored) => check_same(&run_file, "run", stored, &cfg_json)?,
            None => write_atomic(&run_file, &pretty(&cfg_json))?,
        }
        let store_identity = serde_json::json!({
            "model": cfg.model, "map": cfg.map, "env": cfg.env, "seed": cfg.seed,
            "benchmark": cfg.benchmark, "backbones": cfg.backbones,
            "train_episodes": cfg.protocol.train_episodes,
            "dagger_episodes": cfg.protocol.dagger_episodes,
            "dagger_beta": cfg.protocol.dagger_beta,
            "start_checkpoint": cfg.start_checkpoint,
        });
        let store = FeatureStore::open(&dir.join(STORE_FILE), &store_identity)?;

        let env = env_config_for(&cfg.model, &cfg.env);
        let map = map_config_for(&cfg.model, &cfg.map)?;
        let train_specs = pick_train(&train_file, cfg.protocol.train_episodes, cfg.seed)?;
        let val_split = match cfg.protocol.val_episodes {
            None => val_file,
            Some(n) => write_val_subset(&val_file, &dir, n, cfg.seed)?,
        };
        let state_file = dir.join(STATE_FILE);
        let state = if state_file.is_file() {
            read_json::<RunState>(&state_file)?
        } else {
            RunState::default()
        };
        let dir_for_events = dir.join("events");
        let log_path = dir.join(LOG_FILE);
        let log = open_log(&log_path)?;
        let mut r = Run {
            opts: opts.clone(),
            cfg,
            dir,
            state,
            store,
            store_identity,
            backbones,
            env,
            map,
            train_specs,
            val_split,
            scenes_dir,
            log: Mutex::new(log),
            events: Mutex::new(sasra_events::EventWriter::create(&dir_for_events)?),
        };
        if !state_file.is_file() {
            let mut state = RunState::default();
            if let Some(start) = &opts.start_checkpoint {
                state.last = Some(r.import_start(start)?);
                state.round = 1;
                state.collected = 1;
            }
            r.commit(state)?;
        } else {
            r.clean_partial()?;
        }
        r.check_store_complete()?;
        r.log(serde_json::json!({"event": "open", "state": r.state}))?;
        Ok(r)
    }

    /// Takes round 0 from another run's store (`--store-from`) when the two runs' trajectories
    /// would be the same bytes: the same benchmark, seed and frozen encoders, and the same
    /// [`observation_identity`], whatever the models behind them. This run's training episodes
    /// that the source holds are copied; the others (and any already here) are left to the
    /// collection.
    /// Nothing to do once round 0 is collected (a resumed run).
    ///
    /// A `dagger` run collects no round 0 of its own: with `--store-from` its round 0 is the
    /// source's teacher-forcing trajectories, every one of them (an error names how many the
    /// source lacks), and each DAgger epoch trains over them and the rounds so far, as the
    /// paper's aggregated dataset does. A killed import resumes (what was copied stays).
    pub(super) fn import_store(
        &self,
        src: &Path,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<(), ProtocolError> {
        let dagger = self.cfg.protocol.regime == Regime::Dagger;
        if self.state.collected > 0 && !dagger {
            return Ok(());
        }
        if dagger && !self.state.epochs.is_empty() && !self.store.keys()?.iter().any(|k| k.0 == 0) {
            return Err(ProtocolError::Options {
                field: "store_from",
                problem: format!(
                    "{} has trained without teacher-forcing trajectories; it cannot take them now (start it again in another --out)",
                    self.dir.display()
                ),
            });
        }
        let file = if src.is_dir() {
            src.join(STORE_FILE)
        } else {
            src.to_path_buf()
        };
        let same_file = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => false,
        };
        if same_file(&file, self.store.path()) {
            return Err(ProtocolError::Options {
                field: "store_from",
                problem: format!("{} is this run's own store", file.display()),
            });
        }
        let (source, identity) = FeatureStore::open_existing(&file)?;
        let theirs = store_view(&identity, &file)?;
        let ours = store_view(&self.store_identity, self.store.path())?;
        if let Some((field, was, is)) =
            crate::config::first_difference(&theirs, &ours, String::new())
        {
            return Err(ProtocolError::Options {
                field: "store_from",
                problem: format!(
                    "{}: its trajectories were made with {field} = {was}; this run's are made with {field} = {is}, so they are not this run's",
                    file.display()
                ),
            });
        }
        let keys: Vec<(u32, u64)> = self
            .round_specs(0)
            .into_iter()
            .map(|s| (0, s.episode_id))
            .collect();
        let (total, started) = (keys.len(), Instant::now());
        let stage = Stage::Collect { round: 0 };
        let had = self.store.keys()?.len();
        let copied = self
            .store
            .copy_from(&source, &keys, COMMIT_EVERY * 4, |n| {
                progress(Progress {
                    stage,
                    done: had + n,
                    total,
                    loss: None,
                })
            })?;
        if dagger {
            let missing = self.missing_of_round(&self.store.keys()?.into_iter().collect(), 0);
            if missing > 0 {
                return Err(ProtocolError::Options {
                    field: "store_from",
                    problem: format!(
                        "{}: {missing} of this run's {total} training episodes have no teacher-forcing trajectory there (a dagger run trains over its source's whole round 0; give it the teacher-forcing run of the same --train-episodes and --seed)",
                        file.display()
                    ),
                });
            }
        }
        self.log(serde_json::json!({
            "event": "store_import", "from": file, "trajectories": copied,
            "seconds": started.elapsed().as_secs_f64(),
        }))
    }

    /// Copies the `dagger` regime's starting checkpoint into the run (weights, config,
    /// backbones from beside it), checking that it is this model.
    pub(super) fn import_start(&self, weights: &Path) -> Result<String, ProtocolError> {
        let (model, cfg) = load_checkpoint(weights)?;
        if cfg != self.cfg.model {
            check_same(
                weights,
                "checkpoint",
                &to_json(&cfg),
                &to_json(&self.cfg.model),
            )?;
        }
        let name = format!("{CHECKPOINTS_DIR}/start");
        let info = serde_json::json!({"epoch": null, "round": 0, "iteration": 0});
        self.write_checkpoint(&name, &model, None, &info)?;
        Ok(name)
    }
}
