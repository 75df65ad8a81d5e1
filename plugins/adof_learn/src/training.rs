//! The training loop: seeded shuffles, validation, early stopping, time budget.
//!
//! The training loop on burn's Adam and autodiff (burn's `train` feature does not build
//! here): seeded shuffles, the covariance loss, validation after each epoch, the learning
//! rate halved on a plateau, early stopping, and the best epoch's weights kept.

use crate::error::TrainingError;
use std::time::Instant;

use adof_data::dataset::LabelWeighting;
use burn::optim::decay::WeightDecayConfig;
use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::data::{Example, InputEncoder, batch};
use crate::model::{CovarianceNet, ModelConfig, covariance_loss};

/// Settings of one training run.
#[derive(Config, Debug)]
pub struct TrainingConfig {
    /// The architecture.
    pub model: ModelConfig,
    /// Upper bound on epochs.
    #[config(default = 40)]
    pub max_epochs: usize,
    /// Examples per optimiser step.
    #[config(default = 64)]
    pub batch_size: usize,
    /// Adam's initial learning rate.
    #[config(default = 2e-3)]
    pub learning_rate: f64,
    /// Epochs without a better validation loss before stopping (the rate halves after each).
    #[config(default = 3)]
    pub patience: usize,
    /// Weight of ln|S| added to v^T S^-1 v (0: the paper's loss).
    #[config(default = 0.0)]
    pub log_det_weight: f64,
    /// Label weighting before normalising.
    #[config(default = "LabelWeighting::ORIGINAL")]
    pub weighting: LabelWeighting,
    /// Mirror each training example across the gripper's forward axis with probability
    /// 1/2 ([`Example::mirrored`]).
    #[config(default = true)]
    pub mirror: bool,
    /// Seed of the weight initialisation and the shuffles.
    #[config(default = 42)]
    pub seed: u64,
    /// Wall-clock budget in seconds for all members: no epoch starts that would end past
    /// it, judged by the slowest epoch so far of any member (0: none).
    #[config(default = 540.0)]
    pub time_limit_s: f64,
    /// L2 weight decay added to Adam's gradients (0: none).
    #[config(default = 0.0)]
    pub weight_decay: f64,
    /// A model folder of the same architecture whose weights each member starts from
    /// (member i from its member i modulo its count) instead of a fresh initialisation:
    /// fine-tuning, e.g. the spikes scene from the square scene's model.
    #[config(default = "None")]
    pub init: Option<String>,
}

/// Gives a [`TrainingConfig`] written before a setting existed (its architecture
/// included) that setting's default, so model cards of earlier versions keep loading.
pub(crate) fn fill_training_defaults(training: &mut serde_json::Value) {
    let Some(model) = training.get_mut("model") else {
        return;
    };
    crate::inference::fill_config_defaults(model);
    if let Ok(model) = serde_json::from_value::<ModelConfig>(model.clone()) {
        crate::inference::fill_missing_keys(training, &TrainingConfig::new(model));
    }
}

/// Losses after one epoch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpochRecord {
    /// 0-based ensemble member.
    #[serde(default)]
    pub member: usize,
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss over the epoch's batches.
    pub train_loss: f64,
    /// Mean loss on the validation examples.
    pub validation_loss: f64,
    /// Learning rate used in the epoch.
    pub learning_rate: f64,
    /// Seconds since training started.
    pub seconds: f64,
}

/// Why training ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// No better validation loss for `patience` epochs.
    EarlyStopping,
    /// `max_epochs` reached.
    MaxEpochs,
    /// The time budget ran out.
    TimeLimit,
}

/// Progress reports from [`train`] (e.g. a progress bar).
pub trait TrainingObserver {
    /// After each optimiser step: `done` of `total` batches of `epoch`, batch loss.
    fn batch(&mut self, _epoch: usize, _done: usize, _total: usize, _loss: f64) {}
    /// After each epoch's validation.
    fn epoch(&mut self, _record: &EpochRecord, _improved: bool) {}
}

/// An observer that reports nothing.
impl TrainingObserver for () {}

/// The history of one member's training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MemberRun {
    /// Seed of its initialisation and shuffles (the config's seed + member index).
    pub seed: u64,
    /// One record per epoch run.
    pub epochs: Vec<EpochRecord>,
    /// Epoch whose weights were kept.
    pub best_epoch: usize,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Wall-clock seconds of this member.
    pub seconds: f64,
}

/// A finished run: each member's best epoch joined into one network (validation mode,
/// plain device), and the members' histories.
#[derive(Debug)]
pub struct TrainingOutcome {
    /// The ensemble of the members' best weights.
    pub model: CovarianceNet,
    /// One history per member, in member order.
    pub members: Vec<MemberRun>,
    /// Wall-clock seconds in all.
    pub seconds: f64,
}

impl TrainingOutcome {
    /// Every member's epochs, in order.
    pub fn epochs(&self) -> impl Iterator<Item = &EpochRecord> {
        self.members.iter().flat_map(|m| m.epochs.iter())
    }
}

/// The device training runs on: burn's flex CPU backend, or with the `gpu` feature the
/// wgpu backend's default adapter. Inference always runs on flex (one state at a time is
/// faster on the CPU than a round trip to a GPU).
pub fn training_device() -> Device {
    #[cfg(feature = "gpu")]
    let device = Device::wgpu(Default::default());
    #[cfg(not(feature = "gpu"))]
    let device = Device::flex();
    device
}

/// Mean loss of `model` on `examples`, in batches on the model's device.
pub fn mean_loss(
    model: &CovarianceNet,
    encoder: &InputEncoder,
    examples: &[Example],
    batch_size: usize,
    log_det_weight: f64,
    device: &Device,
) -> f64 {
    let mut total = 0.0;
    for chunk in examples.chunks(batch_size.max(1)) {
        let refs: Vec<&Example> = chunk.iter().collect();
        let batch = batch(encoder, &refs, device);
        let loss = covariance_loss(model.forward(batch.inputs), batch.labels, log_det_weight);
        total += f64::from(loss.sum().into_scalar::<f32>());
    }
    total / examples.len().max(1) as f64
}

/// Trains a network on `train`, stopping early on `validation`, on [`training_device`]
/// (the CPU's threads by default): each of the config's members separately, with seeds
/// `seed`, `seed + 1`, ..., then joined ([`CovarianceNet::ensemble`]). The same seed and
/// data give the same run. The time budget covers all members: a member whose first
/// epoch would end past it is not started, and the ensemble has the members trained so
/// far (the first member always runs an epoch).
pub fn train(
    config: &TrainingConfig,
    train: &[Example],
    validation: &[Example],
    observer: &mut dyn TrainingObserver,
) -> Result<TrainingOutcome, TrainingError> {
    config.model.validate()?;
    if train.len() < 2 || validation.is_empty() {
        return Err(TrainingError::TooFewExamples {
            train: train.len(),
            validation: validation.len(),
        });
    }
    let mut budget = Budget {
        start: Instant::now(),
        limit_s: config.time_limit_s,
        slowest_epoch_s: 0.0,
    };
    let init = match &config.init {
        Some(dir) => Some(initial_weights(config, std::path::Path::new(dir))?),
        None => None,
    };
    let mut nets = Vec::new();
    let mut members = Vec::new();
    for member in 0..config.model.members {
        let init = init.as_ref().map(|nets| nets[member % nets.len()].clone());
        let data = (train, validation);
        let Some((net, run)) = train_member(config, member, init, &mut budget, data, observer)?
        else {
            break;
        };
        nets.push(net);
        members.push(run);
    }
    Ok(TrainingOutcome {
        model: CovarianceNet::ensemble(nets).ok_or(TrainingError::NoMember)?,
        members,
        seconds: budget.start.elapsed().as_secs_f64(),
    })
}

/// The members of the model folder `dir` as one-member networks, checked against
/// `config`'s architecture.
fn initial_weights(
    config: &TrainingConfig,
    dir: &std::path::Path,
) -> Result<Vec<CovarianceNet>, TrainingError> {
    let model = crate::TrainedModel::load(dir)?;
    let theirs = model
        .spec()
        .model
        .clone()
        .with_members(1)
        .with_spikes(false);
    let ours = config.model.clone().with_members(1).with_spikes(false);
    if theirs != ours {
        return Err(TrainingError::InitArchitecture {
            dir: dir.to_path_buf(),
            theirs: format!("{theirs:?}"),
            ours: format!("{ours:?}"),
        });
    }
    Ok(model.network().clone().for_inference(false).members())
}

/// The wall-clock budget shared by an ensemble's members.
struct Budget {
    /// When training started.
    start: Instant,
    /// Seconds allowed (0: no limit).
    limit_s: f64,
    /// The longest epoch so far, of any member.
    slowest_epoch_s: f64,
}

impl Budget {
    /// Whether an epoch started now would end past the limit, judged by the slowest epoch.
    fn would_overrun(&self) -> bool {
        self.limit_s > 0.0
            && self.start.elapsed().as_secs_f64() + self.slowest_epoch_s > self.limit_s
    }
}

/// Trains member `member` of `config`'s architecture as a one-member network on
/// `(train, validation)`, from seed `config.seed + member` (its weights from `init` when
/// given). No epoch starts that would overrun `budget`, except the first member's first;
/// `None` when a later member could not start at all.
fn train_member(
    config: &TrainingConfig,
    member: usize,
    init: Option<CovarianceNet>,
    budget: &mut Budget,
    (train, validation): (&[Example], &[Example]),
    observer: &mut dyn TrainingObserver,
) -> Result<Option<(CovarianceNet, MemberRun)>, TrainingError> {
    let member_start = Instant::now();
    let architecture = &config.model.clone().with_members(1);
    let seed = config.seed.wrapping_add(member as u64);
    let plain = training_device();
    let device = plain.clone().autodiff();
    device.seed(seed);
    let encoder = InputEncoder::new(architecture);
    let mut model = architecture.init(&device);
    if let Some(init) = init {
        model = model.load_record(init.into_record());
    }
    let weight_decay =
        (config.weight_decay > 0.0).then(|| WeightDecayConfig::new(config.weight_decay as f32));
    let mut optimizer = AdamConfig::new().with_weight_decay(weight_decay).init();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..train.len()).collect();
    let batch_size = config.batch_size.max(2);
    let mut learning_rate = config.learning_rate;
    let mut best: Option<(f64, CovarianceNet, usize)> = None;
    let mut epochs = Vec::new();
    let mut stale = 0;
    let mut stop_reason = StopReason::MaxEpochs;
    for epoch in 1..=config.max_epochs {
        let epoch_start = Instant::now();
        if (epoch > 1 || member > 0) && budget.would_overrun() {
            stop_reason = StopReason::TimeLimit;
            break;
        }
        order.shuffle(&mut rng);
        // Batch norm needs two examples: a last batch of one is dropped.
        let batches: Vec<&[usize]> = order.chunks(batch_size).filter(|c| c.len() > 1).collect();
        let (mut sum, mut count) = (0.0, 0);
        for (index, chunk) in batches.iter().enumerate() {
            let owned: Vec<Example> = chunk
                .iter()
                .map(|&i| {
                    let mirror = config.mirror && rng.random_bool(0.5);
                    if mirror {
                        train[i].mirrored()
                    } else {
                        train[i]
                    }
                })
                .collect();
            let examples: Vec<&Example> = owned.iter().collect();
            let batch = batch(&encoder, &examples, &device);
            let loss = covariance_loss(
                model.forward(batch.inputs),
                batch.labels,
                config.log_det_weight,
            )
            .mean();
            let value = f64::from(loss.clone().into_scalar::<f32>());
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optimizer.step(learning_rate, model, grads);
            sum += value * chunk.len() as f64;
            count += chunk.len();
            observer.batch(epoch, index + 1, batches.len(), value);
        }
        let snapshot = model.valid();
        let validation_loss = mean_loss(
            &snapshot,
            &encoder,
            validation,
            256,
            config.log_det_weight,
            &plain,
        );
        if !validation_loss.is_finite() {
            return Err(TrainingError::Diverged {
                loss: validation_loss,
                epoch,
            });
        }
        let record = EpochRecord {
            member,
            epoch,
            train_loss: sum / count.max(1) as f64,
            validation_loss,
            learning_rate,
            seconds: budget.start.elapsed().as_secs_f64(),
        };
        epochs.push(record);
        budget.slowest_epoch_s = budget
            .slowest_epoch_s
            .max(epoch_start.elapsed().as_secs_f64());
        let improved = best
            .as_ref()
            .is_none_or(|(loss, _, _)| validation_loss < *loss);
        observer.epoch(&record, improved);
        if improved {
            best = Some((validation_loss, snapshot, epoch));
            stale = 0;
        } else {
            stale += 1;
            learning_rate *= 0.5;
            if stale >= config.patience {
                stop_reason = StopReason::EarlyStopping;
                break;
            }
        }
    }
    let Some((_, model, best_epoch)) = best else {
        return match member {
            0 => Err(TrainingError::NoEpoch),
            _ => Ok(None),
        };
    };
    let run = MemberRun {
        seed,
        epochs,
        best_epoch,
        stop_reason,
        seconds: member_start.elapsed().as_secs_f64(),
    };
    Ok(Some((model, run)))
}
