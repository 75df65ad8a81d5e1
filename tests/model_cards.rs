//! The shipped models' cards: where their data came from, and older cards.
//!
//! The shipped cards name their data from the dataset's root, so they read the same on
//! every machine, and a card written before a training setting existed loads with that
//! setting's default.

use crate::common::shipped;

#[test]
fn shipped_cards_name_their_data_from_the_datasets_root() {
    for name in crate::shipped_models::shipped_names() {
        let card = adof_learn::ModelCard::load(&shipped(name).join("card.json")).unwrap();
        let scene = if name.starts_with("square") {
            "Dataset_square_boxes"
        } else {
            "Dataset_boxes_with_poles"
        };
        assert_eq!(
            card.data.sources,
            [format!("reference-2d/{scene}")],
            "{name}"
        );
        for file in &card.data.test_files {
            assert!(std::path::Path::new(file).is_relative(), "{name}: {file}");
        }
    }
}

#[test]
fn the_default_models_cards_hold_their_weights_hash_and_the_recipes_new_person_figures() {
    for name in ["square-balanced", "spikes-balanced"] {
        let dir = shipped(name);
        let card = adof_learn::ModelCard::load(&dir.join("card.json")).unwrap();
        let weights = std::fs::read(dir.join("weights.bpk")).unwrap();
        assert_eq!(
            card.weights_blake3.as_deref(),
            Some(adof_learn::weights_blake3(&weights).as_str()),
            "{name}"
        );
        let new_person = card.new_person.as_ref().expect(name);
        let people: Vec<&str> = new_person
            .people
            .iter()
            .map(|p| p.person.as_str())
            .collect();
        let expected = if name.starts_with("square") {
            ["FoP", "PbY", "sDJRPFA_100"]
        } else {
            ["FmP", "GmP", "YmP_K"]
        };
        assert_eq!(people, expected, "{name}");
        // Pooled is the row-weighted mean of the people's figures.
        let rows: usize = new_person.people.iter().map(|p| p.scores.rows).sum();
        let c2: f64 = new_person
            .people
            .iter()
            .map(|p| p.scores.c2 * p.scores.rows as f64)
            .sum::<f64>()
            / rows as f64;
        assert_eq!(new_person.pooled.rows, rows, "{name}");
        assert!((new_person.pooled.c2 - c2).abs() < 1e-9, "{name}");
        assert!(
            card.training.model.symmetric && card.split.balance_people,
            "{name}"
        );
    }
}

#[test]
fn cards_written_before_a_training_setting_existed_load_with_its_default() {
    let text = std::fs::read_to_string(shipped("spikes-mlp").join("card.json")).unwrap();
    let mut older: serde_json::Value = serde_json::from_str(&text).unwrap();
    // Settings added after the first cards: weight decay, dead zone, fold, fingers.
    older["training"]
        .as_object_mut()
        .unwrap()
        .remove("weight_decay");
    older["training"]["model"]
        .as_object_mut()
        .unwrap()
        .remove("fingers");
    let split = older["split"].as_object_mut().unwrap();
    split.remove("dead_zone");
    split.remove("fold");
    let dir = crate::common::scratch_dir("older-card");
    let path = dir.join("card.json");
    std::fs::write(&path, older.to_string()).unwrap();
    let card = adof_learn::ModelCard::load(&path).unwrap();
    assert_eq!(card.training.weight_decay, 0.0);
    assert!(!card.training.model.fingers);
    assert_eq!(card.split.dead_zone, 0.0);
    assert_eq!(card.split.fold, None);
    assert_eq!(card.training.model.members, 5, "what the file has stays");
}
