//! Kept encodings give the bits of the full forward pass.
//!
//! Kept encodings: an image input given its encoding skips the convs and most of the first
//! dense layer with the bits of the full pass, a model reuses the encoding of an image sent
//! again as the same `Arc`, and a DoF source sends an unchanged picture that way.

use std::sync::{Arc, Mutex};

use adof_core::observation::Observation;
use adof_core::{CompleteDofSet, cardinal};
use adof_gripper::{DofSource, SourceInput};
use adof_infer::{InferenceMode, ModelSource, Predictor};
use adof_learn::observation::Rasterizer;
use adof_learn::{
    CompiledNet, InputKind, ModelError, ModelInput, NetInput, TrainedModel, encoding_statistics,
};
use adof_sim::{GripperObservation, GripperState, ObservationSource};

use crate::common::{encoded_fixture_rows, fixture_rows, shipped};

fn bits(values: &[f32]) -> Vec<u32> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Checks `net` on `rows` (flat, the fingers last): the encodings the full pass gives,
/// handed back for every other input with other fingers, give the bits of the full pass.
fn check_encodings(net: &CompiledNet, rows: &[Vec<f32>], name: &str) {
    let len = net.encoding_len();
    assert!(len > 0, "{name}");
    let inputs: Vec<NetInput> = rows
        .iter()
        .map(|r| NetInput::of_row(r, net.main_len()))
        .collect();
    let mut encodings = Vec::new();
    let full = net.forward_encoded(&inputs, &mut encodings).unwrap();
    assert_eq!(bits(&full), bits(&net.forward_inputs(&inputs).unwrap()));
    assert_eq!(encodings.len(), rows.len() * len, "{name}");
    // The same images with the fingers moved: the fingers are not part of the encoding.
    let moved: Vec<Vec<f32>> = rows
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let mut row = row.clone();
            *row.last_mut().unwrap() = (i % 5) as f32 / 4.0 + 0.1;
            row
        })
        .collect();
    let fresh: Vec<NetInput> = moved
        .iter()
        .map(|r| NetInput::of_row(r, net.main_len()))
        .collect();
    let reference = net.forward_inputs(&fresh).unwrap();
    assert_ne!(
        bits(&reference),
        bits(&full),
        "{name}: the fingers change S"
    );
    let reusing: Vec<NetInput> = fresh
        .iter()
        .enumerate()
        .map(|(i, input)| NetInput {
            encoding: (i % 2 == 0).then(|| &encodings[i * len..(i + 1) * len]),
            ..*input
        })
        .collect();
    let mut again = Vec::new();
    let reused = net.forward_encoded(&reusing, &mut again).unwrap();
    assert_eq!(bits(&reused), bits(&reference), "{name}");
    assert_eq!(bits(&again), bits(&encodings), "{name}: the same encodings");
    // An encoding of another length is an error, not a panic.
    let wrong = NetInput {
        encoding: Some(&encodings[..len - 1]),
        ..fresh[0]
    };
    assert!(net.forward_inputs(&[wrong]).is_err(), "{name}");
}

#[test]
fn an_input_given_its_encoding_gives_the_bits_of_the_full_pass() {
    for (name, fixture_dir) in [("square-cnn", "square"), ("spikes-cnn", "spikes")] {
        let model = TrainedModel::load(&shipped(name)).unwrap();
        assert!(model.spec().model.fingers, "{name} reads the fingers");
        let step = fixture_rows(fixture_dir).len() / 24 + 1;
        let rows = encoded_fixture_rows(&model, fixture_dir, step);
        check_encodings(model.compiled().unwrap(), &rows, name);
    }
    // An ensemble of two members with the fingers: each member's part of the encoding.
    let config = adof_learn::ModelConfig::new(InputKind::Cnn)
        .with_image_size(32)
        .with_conv_channels(vec![4, 8, 8])
        .with_hidden(vec![16, 8])
        .with_members(2)
        .with_vectors(5)
        .with_fingers(true);
    let device = burn::prelude::Device::flex();
    let spec = adof_learn::ModelSpec {
        format: adof_learn::inference::FORMAT,
        model: config.clone(),
        weighting: adof_data::dataset::LabelWeighting::ORIGINAL,
    };
    let model = TrainedModel::new(spec, config.init(&device));
    let net = model.compiled().unwrap();
    assert_eq!(net.encoding_len(), 2 * 16);
    let rows = encoded_fixture_rows(&model, "square", 97);
    check_encodings(net, &rows, "ensemble");
    // The MLPs have no convs, so nothing to keep.
    let mlp = TrainedModel::load(&shipped("square-mlp")).unwrap();
    assert!(mlp.compiled().is_none_or(|net| net.encoding_len() == 0));
}

#[test]
fn a_model_reuses_the_encoding_of_an_image_sent_again() {
    let model = TrainedModel::load(&shipped("square-cnn")).unwrap();
    let rows = fixture_rows("square");
    let rasterizer = Rasterizer {
        size: 64,
        spikes: false,
    };
    let image = Arc::new(rasterizer.render(&rows[rows.len() / 2]));
    let input = |image: &Arc<Observation>, fingers| ModelInput::Image {
        image: image.clone(),
        fingers,
    };
    // Counted per thread, so other tests running meanwhile do not enter the figures.
    let before = encoding_statistics();
    let open = model.predict(&input(&image, 0.0)).unwrap();
    let closing = model.predict(&input(&image, 0.6)).unwrap();
    let copy = Arc::new((*image).clone());
    let fresh = model.predict(&input(&copy, 0.6)).unwrap();
    let figures = encoding_statistics().since(before);
    assert_eq!((figures.computed, figures.reused), (2, 1), "{figures:?}");
    assert_eq!(closing.matrix(), fresh.matrix(), "the same bits");
    assert_ne!(open.matrix(), closing.matrix(), "the fingers were read");
    // In one batch beside other images, too.
    let other = Arc::new(rasterizer.render(&rows[0]));
    let batch = model.predict_batch(&[input(&other, 0.2), input(&image, 0.6)]);
    assert_eq!(batch[1].as_ref().unwrap().matrix(), fresh.matrix());
}

/// A predictor that records the images it is sent (their `Arc`s) and answers cardinal DoFs.
#[derive(Default)]
struct RecordingPredictor {
    sent: Mutex<Vec<(Arc<Observation>, f64)>>,
}

impl Predictor for RecordingPredictor {
    fn name(&self) -> String {
        "recording".into()
    }
    fn image_size(&self) -> Option<usize> {
        Some(16)
    }
    fn predict(&self, input: &ModelInput) -> Result<CompleteDofSet, ModelError> {
        if let ModelInput::Image { image, fingers } = input {
            self.sent.lock().unwrap().push((image.clone(), *fingers));
        }
        Ok(cardinal::planar_gripper())
    }
}

#[test]
fn a_source_sends_an_unchanged_picture_as_the_image_before() {
    let predictor = Arc::new(RecordingPredictor::default());
    let mut source = ModelSource::new(predictor.clone()).with_mode(InferenceMode::Inline);
    let picture = |lit: usize| {
        let mut image = Observation::blank(16);
        image.data[lit] = 1.0;
        image
    };
    let mut observation = GripperObservation::default();
    let mut poll = |observation: &GripperObservation, fingers: f32| {
        let state = GripperState {
            fingers,
            ..Default::default()
        };
        source.poll(&SourceInput {
            state: &state,
            observation: Some(observation),
            applies_now: true,
        });
    };
    observation.replace(picture(5), ObservationSource::Camera);
    let first = observation.image.clone();
    poll(&observation, 0.0);
    // The same picture drawn again keeps its `Arc`; with the fingers moved it is sent again.
    observation.replace(picture(5), ObservationSource::Camera);
    assert!(Arc::ptr_eq(&observation.image, &first));
    assert_eq!(observation.revision, 2);
    poll(&observation, 0.5);
    // Nothing changed but the revision: nothing is sent.
    observation.replace(picture(5), ObservationSource::Camera);
    poll(&observation, 0.5);
    // A new picture goes as it is.
    observation.replace(picture(9), ObservationSource::Camera);
    let second = observation.image.clone();
    poll(&observation, 0.5);
    let sent = predictor.sent.lock().unwrap();
    assert_eq!(
        sent.len(),
        3,
        "{:?}",
        sent.iter().map(|s| s.1).collect::<Vec<_>>()
    );
    assert!(Arc::ptr_eq(&sent[0].0, &first) && sent[0].1 == 0.0);
    assert!(Arc::ptr_eq(&sent[1].0, &first) && sent[1].1 == 0.5);
    assert!(Arc::ptr_eq(&sent[2].0, &second));
}
