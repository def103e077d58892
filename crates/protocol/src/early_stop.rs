//! Early stopping on val_seen: after each validation, whether the epoch is the new best, and
//! whether teacher forcing has run out of patience. Pure, so it is tested on scripted scores.

use sasra_metrics::Aggregate;

use crate::run::RunState;

/// Records the validation `stats` of `epoch` (the epoch just validated, counted in
/// `state.epochs_in_round` already) in `state`'s `best`, `since_best` and `stopped_early`;
/// `best` is the validation of `state.best`.
pub(crate) fn after_validation(
    state: &mut RunState,
    best: Option<&Aggregate>,
    epoch: usize,
    stats: &Aggregate,
    patience: usize,
    max_epochs: usize,
) {
    let better = match best {
        None => true,
        // SPL, then SR; a tie goes to the later epoch (validation cannot tell them apart,
        // so the longer-trained model is kept) and does not count against the patience: a
        // model that reaches no goal yet is not stopped for it, nor kept at its first epoch.
        Some(best) => {
            let key = |s: &Aggregate| (s.mean.spl, s.mean.success);
            key(stats) >= key(best)
        }
    };
    if better {
        state.best = Some(epoch);
    }
    if state.round == 0 {
        state.since_best = if better { 0 } else { state.since_best + 1 };
        if state.since_best >= patience && state.epochs_in_round < max_epochs {
            state.stopped_early = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sasra_metrics::EpisodeMetrics;

    /// A validation of mean SPL `spl` and SR `sr` (the other metrics play no part).
    fn val(spl: f64, sr: f64) -> Aggregate {
        let m = EpisodeMetrics::from_values([0.0; EpisodeMetrics::COUNT]);
        Aggregate {
            mean: EpisodeMetrics {
                spl,
                success: sr,
                ..m
            },
            num_episodes: 3,
        }
    }

    /// A run's state with every epoch's validation, as the run keeps them.
    #[derive(Default)]
    struct Script {
        state: RunState,
        vals: Vec<Aggregate>,
    }

    impl Script {
        /// Trains and validates one epoch of `state.round` the way the run does: the epoch is
        /// counted in the round, then validated.
        fn epoch(&mut self, stats: Aggregate, patience: usize, max_epochs: usize) {
            let epoch = self.vals.len();
            self.state.epochs_in_round += 1;
            let best = self.state.best.map(|b| self.vals[b]);
            after_validation(
                &mut self.state,
                best.as_ref(),
                epoch,
                &stats,
                patience,
                max_epochs,
            );
            self.vals.push(stats);
        }
    }

    /// Teacher forcing on a script of validations, as far as the run would go: until the
    /// patience or `max_epochs` runs out (the condition of `Run::round_over`) or the script
    /// does.
    fn teacher_forcing(script: &[(f64, f64)], patience: usize, max_epochs: usize) -> Script {
        let mut run = Script::default();
        for &(spl, sr) in script {
            run.epoch(val(spl, sr), patience, max_epochs);
            let s = &run.state;
            if s.epochs_in_round >= max_epochs || s.since_best >= patience {
                break;
            }
        }
        run
    }

    // Catches a patience counted off by one (`>` for `>=`, or the count not reset on a better
    // epoch), and a best that follows the latest epoch rather than the highest SPL: the script
    // goes on after the stop with a score that would win, so a run that failed to stop would
    // end with another best and more epochs.
    #[test]
    fn a_run_that_falls_for_patience_epochs_stops_there_and_keeps_the_argmax() {
        let script = [
            (0.1, 0.2),
            (0.3, 0.4),
            (0.2, 0.5),
            (0.5, 0.6), // epoch 3: the best; the count restarts
            (0.4, 0.6),
            (0.45, 0.7),
            (0.2, 0.3), // epoch 6: the third without a better SPL
            (0.9, 1.0),
        ];
        let run = teacher_forcing(&script, 3, 20);
        assert_eq!(run.vals.len(), 7);
        assert_eq!((run.state.best, run.state.since_best), (Some(3), 3));
        assert!(run.state.stopped_early);
        // One short of the patience: not stopped yet.
        let run = teacher_forcing(&script[..6], 3, 20);
        assert_eq!((run.state.best, run.state.since_best), (Some(3), 2));
        assert!(!run.state.stopped_early);
    }

    // Catches `>` for `>=`: the first of equal epochs kept, and the ties counted against the
    // patience (this run would stop at epoch 3 with best 1).
    #[test]
    fn a_tie_goes_to_the_later_epoch_and_does_not_count_against_the_patience() {
        let script = [(0.2, 0.2), (0.4, 0.5), (0.4, 0.5), (0.4, 0.5), (0.4, 0.5)];
        let run = teacher_forcing(&script, 2, 20);
        assert_eq!(run.vals.len(), 5);
        assert_eq!((run.state.best, run.state.since_best), (Some(4), 0));
        assert!(!run.state.stopped_early);
    }

    // Catches SR ignored (epoch 1 would not win), SR weighed against SPL (epoch 3 has the
    // higher SPL and a far lower SR, and wins), or the two compared the other way round.
    #[test]
    fn spl_decides_and_sr_breaks_its_ties() {
        let script = [(0.3, 0.5), (0.3, 0.6), (0.3, 0.4), (0.31, 0.1), (0.2, 0.9)];
        let mut run = Script::default();
        let mut bests = Vec::new();
        for &(spl, sr) in &script {
            run.epoch(val(spl, sr), 10, 20);
            bests.push(run.state.best.unwrap());
        }
        assert_eq!(bests, [0, 1, 1, 3, 3]);
        assert_eq!(run.state.since_best, 1);
    }

    // Catches a model that reaches no goal being stopped for it (zero scores counted as no
    // improvement) or kept at its first epoch (the tie going to the earlier one): it trains
    // to `max_epochs` and keeps the last.
    #[test]
    fn a_model_scoring_zero_throughout_trains_to_max_epochs_and_keeps_the_last() {
        let run = teacher_forcing(&[(0.0, 0.0); 30], 2, 6);
        assert_eq!(run.vals.len(), 6);
        assert_eq!((run.state.best, run.state.since_best), (Some(5), 0));
        assert!(!run.state.stopped_early);
    }

    // Catches `<=` for `<`: the patience running out at the last allowed epoch ends teacher
    // forcing, but not early.
    #[test]
    fn patience_running_out_at_max_epochs_is_not_an_early_stop() {
        let script = [(0.5, 0.5), (0.6, 0.6), (0.4, 0.4), (0.3, 0.3)];
        let run = teacher_forcing(&script, 2, 4);
        assert_eq!(run.vals.len(), 4);
        assert_eq!((run.state.best, run.state.since_best), (Some(1), 2));
        assert!(!run.state.stopped_early);
        // With one more epoch allowed the same run stops early.
        let run = teacher_forcing(&script, 2, 5);
        assert_eq!(run.vals.len(), 4);
        assert!(run.state.stopped_early);
    }

    // Catches early stopping applied to DAgger rounds: their falling scores neither count
    // against the patience nor stop anything, and a better DAgger epoch still becomes the best.
    #[test]
    fn dagger_rounds_keep_the_best_but_never_stop_early() {
        let mut run = teacher_forcing(&[(0.5, 0.5), (0.4, 0.4)], 3, 20);
        assert_eq!((run.state.best, run.state.since_best), (Some(0), 1));
        run.state.round = 1;
        run.state.epochs_in_round = 0;
        for _ in 0..5 {
            run.epoch(val(0.1, 0.1), 3, 20);
        }
        assert_eq!((run.state.best, run.state.since_best), (Some(0), 1));
        assert!(!run.state.stopped_early);
        run.epoch(val(0.7, 0.1), 3, 20);
        assert_eq!((run.state.best, run.state.since_best), (Some(7), 1));
        assert!(!run.state.stopped_early);
    }
}
