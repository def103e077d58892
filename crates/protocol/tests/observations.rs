//! Which models can share a feature store (`--store-from`): the ones whose teacher-forcing
//! trajectories are the same bytes, as `observation_identity` says.

use sasra_env::EnvConfig;
use sasra_map::MapConfig;
use sasra_model::{Ablation, MapPosition, ModelConfig, ModelKind, Preset};
use sasra_protocol::observation_identity;

fn identity(kind: ModelKind, ablation: Option<Ablation>, preset: Preset) -> serde_json::Value {
    let model = ModelConfig::preset(kind, ablation, preset).unwrap();
    observation_identity(&model, &MapConfig::default(), &EnvConfig::default()).unwrap()
}

#[test]
fn the_blind_to_the_map_share_one_store_and_the_models_with_a_map_another() {
    for preset in [Preset::Tiny, Preset::Quick, Preset::Paper] {
        let blind = identity(ModelKind::Seq2Seq, None, preset);
        assert_eq!(identity(ModelKind::Cma, None, preset), blind);
        assert_eq!(
            identity(ModelKind::Sasra, Some(Ablation::NoSm), preset),
            blind
        );
        assert!(blind["map"].is_null(), "{blind}");

        let mapped = identity(ModelKind::Sasra, None, preset);
        assert_ne!(mapped, blind);
        assert!(mapped["map"].is_object(), "{mapped}");
        for (kind, ablation) in [
            (ModelKind::Sasra, Some(Ablation::NoHad)),
            (ModelKind::Seq2SeqSm, None),
            (ModelKind::CmaSm, None),
        ] {
            assert_eq!(
                identity(kind, ablation, preset),
                mapped,
                "{kind:?} {ablation:?}"
            );
        }
        let mut directional = ModelConfig::preset(ModelKind::Sasra, None, preset).unwrap();
        directional.map_position = MapPosition::Directional;
        let id = observation_identity(&directional, &MapConfig::default(), &EnvConfig::default());
        assert_eq!(id.unwrap(), mapped);
    }
    // Other cameras are other observations.
    let tiny = identity(ModelKind::Seq2Seq, None, Preset::Tiny);
    assert_ne!(tiny, identity(ModelKind::Seq2Seq, None, Preset::Quick));
}
