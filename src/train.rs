//! `adof train`: a covariance network trained on demonstrations.
//!
//! `adof train`: reads the demonstrations, splits them by whole files, trains a covariance
//! network with a progress bar, and writes the model folder (weights, `model.json`, model
//! card, loss plot).

use std::path::PathBuf;

use adof_data::dataset::{Fold, LabelWeighting};
use adof_data::reference_data::{DataFile, read_paths};
use adof_learn::inference::{CARD_FILE, FORMAT, PLOT_FILE, WEIGHTS_FILE};
use adof_learn::{
    BaselineCovariances, DataSplit, EpochRecord, InputKind, MemberRun, ModelCard, ModelConfig,
    ModelSpec, SplitOptions, TrainedModel, TrainingConfig, TrainingObserver, TrainingRun, train,
    weights_blake3,
};
use indicatif::{ProgressBar, ProgressStyle};
use plotters::style::RGBColor;

use crate::error::{AppError, AppResult};
use crate::plot::{LinePlot, Series};

/// Options of `adof train`.
#[derive(clap::Args, Debug, Clone)]
pub struct TrainOptions {
    /// CSV files or folders (read recursively) in the reference format.
    #[arg(long = "data", required = true, num_args = 1..)]
    pub data: Vec<PathBuf>,
    /// Network input: `cnn` (gripper-centric image) or `mlp` (8 polar features); with
    /// `--fingers` either also reads the fingers' closure.
    #[arg(long, value_parser = parse_input)]
    pub input: InputKind,
    /// The model folder to write, e.g. `assets/models/square-cnn`.
    #[arg(long)]
    pub out: PathBuf,
    /// The boxes carry spikes (drawn into the image).
    #[arg(long)]
    pub spikes: bool,
    /// Upper bound on epochs (early stopping usually ends sooner).
    #[arg(long, default_value_t = 40)]
    pub epochs: usize,
    /// Examples per step.
    #[arg(long, default_value_t = 64)]
    pub batch_size: usize,
    /// Adam's initial learning rate.
    #[arg(long, default_value_t = 2e-3)]
    pub learning_rate: f64,
    /// Epochs without improvement before stopping.
    #[arg(long, default_value_t = 3)]
    pub patience: usize,
    /// Keep every k-th row (the original: 10).
    #[arg(long, default_value_t = 5)]
    pub step: usize,
    /// Stick commands (forward, sideways, rotation) of a smaller magnitude read as no input
    /// in all three parts: a drifting gamepad stick (0: the commands as recorded).
    #[arg(long, default_value_t = 0.0)]
    pub dead_zone: f64,
    /// Share of the files held out for testing.
    #[arg(long, default_value_t = 0.1)]
    pub test_fraction: f64,
    /// Hold out fold K of N of the files instead (`--fold 3/12`; `adof crossval` runs all).
    #[arg(long, value_parser = parse_fold)]
    pub fold: Option<Fold>,
    /// Share of the training sequences used for early stopping.
    #[arg(long, default_value_t = 0.1)]
    pub validation_fraction: f64,
    /// Seed of the split, the initial weights and the shuffles.
    #[arg(long, default_value_t = 42)]
    pub seed: u64,
    /// Side of the input image in pixels (CNN).
    #[arg(long, default_value_t = 64)]
    pub image_size: usize,
    /// Output vectors k of the covariance layer.
    #[arg(long, default_value_t = 12)]
    pub vectors: usize,
    /// The covariance layer's eps: the share of I / 4 mixed into each predicted S.
    #[arg(long, default_value_t = 0.05)]
    pub eps: f64,
    /// Widths of the dense layers, e.g. `64,64`.
    #[arg(long, value_delimiter = ',', default_value = "64,64")]
    pub hidden: Vec<usize>,
    /// Output channels of the conv blocks (CNN), e.g. `8,16,16,32`.
    #[arg(long, value_delimiter = ',', default_value = "8,16,16,32")]
    pub conv_channels: Vec<usize>,
    /// Weight of ln|S| in the loss (0: the paper's loss).
    #[arg(long, default_value_t = 0.0)]
    pub log_det_weight: f64,
    /// Label weighting: `original` (1, 1, 50/70, 5000) or `unit`.
    #[arg(long, default_value = "original", value_parser = parse_weighting)]
    pub weighting: LabelWeighting,
    /// Do not mirror training examples across the gripper's forward axis.
    #[arg(long)]
    pub no_mirror: bool,
    /// Train this many members (seeds `seed`, `seed + 1`, ...) and average their S.
    #[arg(long, default_value_t = 1)]
    pub members: usize,
    /// Give the network the fingers' closure as well (estimated from the recorded grasp
    /// commands; measured in a live scene).
    #[arg(long)]
    pub fingers: bool,
    /// Start every member from this model's weights (a folder or a shipped model's name of
    /// the same architecture): fine-tuning.
    #[arg(long)]
    pub init: Option<String>,
    /// Time budget in seconds for all members: no epoch starts that would end past it,
    /// judged by the slowest epoch so far (0: no limit).
    #[arg(long, default_value_t = 540.0)]
    pub time_limit: f64,
    /// Give every demonstrator (the folder its files lie in) the same share of the
    /// training examples, repeating the examples of those who recorded less.
    #[arg(long)]
    pub balance_people: bool,
    /// Enforce the scene's mirror symmetry at inference: S is the mean of the input's and
    /// its mirror's mapped back (saved in `model.json`; training is unchanged).
    #[arg(long)]
    pub symmetric: bool,
    /// L2 weight decay added to Adam's gradients (0: none).
    #[arg(long, default_value_t = 0.0)]
    pub weight_decay: f64,
    /// Write into the card the new-person figures of `adof crossval --by person`'s folder
    /// (checked to be this recipe's) for `adof train`.
    #[arg(long)]
    pub new_person: Option<PathBuf>,
}

/// Parses `K/N` (fold K of N, from 1).
fn parse_fold(text: &str) -> AppResult<Fold> {
    let invalid = || AppError::Arguments(format!("`{text}` is not a fold K/N with 1 <= K <= N"));
    let (index, count) = text.split_once('/').ok_or_else(invalid)?;
    let index: usize = index.trim().parse().map_err(|_| invalid())?;
    let count: usize = count.trim().parse().map_err(|_| invalid())?;
    if index == 0 || index > count {
        return Err(invalid());
    }
    Ok(Fold {
        index: index - 1,
        count,
    })
}

fn parse_input(text: &str) -> AppResult<InputKind> {
    match text {
        "cnn" => Ok(InputKind::Cnn),
        "mlp" => Ok(InputKind::Mlp),
        other => Err(AppError::Arguments(format!(
            "unknown input `{other}` (cnn or mlp)"
        ))),
    }
}

/// Parses `original` or `unit`.
pub fn parse_weighting(text: &str) -> AppResult<LabelWeighting> {
    match text {
        "original" => Ok(LabelWeighting::ORIGINAL),
        "unit" => Ok(LabelWeighting::UNIT),
        other => Err(AppError::Arguments(format!(
            "unknown weighting `{other}` (original or unit)"
        ))),
    }
}

impl TrainOptions {
    fn training_config(&self) -> TrainingConfig {
        let model = ModelConfig::new(self.input)
            .with_spikes(self.spikes)
            .with_image_size(self.image_size)
            .with_vectors(self.vectors)
            .with_eps(self.eps)
            .with_hidden(self.hidden.clone())
            .with_conv_channels(self.conv_channels.clone())
            .with_members(self.members)
            .with_fingers(self.fingers)
            .with_symmetric(self.symmetric);
        TrainingConfig::new(model)
            .with_max_epochs(self.epochs)
            .with_batch_size(self.batch_size)
            .with_learning_rate(self.learning_rate)
            .with_patience(self.patience)
            .with_log_det_weight(self.log_det_weight)
            .with_weighting(self.weighting)
            .with_mirror(!self.no_mirror)
            .with_seed(self.seed)
            .with_time_limit_s(self.time_limit)
            .with_weight_decay(self.weight_decay)
            .with_init(self.init_location().map(|location| location.to_string()))
    }

    /// Where `--init`'s model is.
    fn init_location(&self) -> Option<adof_learn::ModelLocation> {
        let catalog = crate::models::catalog();
        self.init.as_ref().map(|name| catalog.resolve(name))
    }
}

/// A progress bar per epoch, with the running and validation losses.
struct EpochBars {
    bar: Option<ProgressBar>,
    /// Whether an ensemble is trained (lines name the member).
    several: bool,
}

impl TrainingObserver for EpochBars {
    fn batch(&mut self, epoch: usize, done: usize, total: usize, loss: f64) {
        let bar = self.bar.get_or_insert_with(|| {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template("epoch {prefix:>3} [{bar:30}] {pos}/{len} {msg}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            bar.set_prefix(epoch.to_string());
            bar
        });
        bar.set_position(done as u64);
        if done.is_multiple_of(20) || done == total {
            bar.set_message(format!("batch loss {loss:.3}"));
        }
    }

    fn epoch(&mut self, record: &EpochRecord, improved: bool) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        let member = if self.several {
            format!("member {} ", record.member)
        } else {
            String::new()
        };
        println!(
            "{member}epoch {:>3}: train {:.4}  validation {:.4}{}  lr {:.1e}  {:.0} s",
            record.epoch,
            record.train_loss,
            record.validation_loss,
            if improved { " *" } else { "  " },
            record.learning_rate,
            record.seconds
        );
    }
}

/// Runs `adof train`.
pub fn run_train(options: &TrainOptions) -> AppResult<()> {
    options.training_config().model.validate()?;
    let files = read_paths(&options.data)?;
    train_on(options, files).map(|_| ())
}

/// Trains on `files` (read from `options.data`) as `options` say, writes the model folder
/// and returns its card.
pub fn train_on(options: &TrainOptions, files: Vec<DataFile>) -> AppResult<ModelCard> {
    if let Some(adof_learn::ModelLocation::BuiltIn(model)) = options.init_location() {
        return Err(AppError::Arguments(format!(
            "--init {}: training starts from a model folder, and this one is only built in: \
             `adof models --export {} --out DIR` writes its folder, then pass --init DIR",
            model.name, model.name
        )));
    }
    let config = options.training_config();
    config.model.validate()?;
    let file_count = files.len();
    let split_options = SplitOptions {
        test_fraction: options.test_fraction,
        fold: options.fold,
        validation_fraction: options.validation_fraction,
        seed: options.seed,
        step: options.step,
        dead_zone: options.dead_zone,
        balance_people: options.balance_people,
    };
    let new_person = options
        .new_person
        .as_deref()
        .map(|dir| crate::new_person::new_person_figures(dir, &config, &split_options))
        .transpose()?;
    let split = DataSplit::new(files, &split_options, &config.weighting);
    if let Some(fold) = options.fold.filter(|_| split.test_files.is_empty()) {
        return Err(AppError::Arguments(format!(
            "fold {} of {} holds out no file: there are only {file_count} files",
            fold.index + 1,
            fold.count
        )));
    }
    println!(
        "{file_count} files: {} train / {} validation / {} test examples ({} test files), every {} row",
        split.train.len(),
        split.validation.len(),
        split.test.len(),
        split.test_files.len(),
        options.step
    );
    let train_rows: Vec<_> = split.train.iter().map(|e| e.row).collect();
    let baselines = BaselineCovariances::from_rows(&train_rows, &config.weighting)
        .ok_or_else(|| AppError::Input("no labelled training rows".into()))?;
    let outcome = train(
        &config,
        &split.train,
        &split.validation,
        &mut EpochBars {
            bar: None,
            several: config.model.members > 1,
        },
    )?;
    let trained = outcome.members.len();
    if trained < config.model.members {
        println!(
            "the time budget ran out after {trained} of {} members: the ensemble has {trained}",
            config.model.members
        );
    }
    let spec = ModelSpec {
        format: FORMAT,
        model: config.model.clone().with_members(trained),
        weighting: config.weighting,
    };
    let model = TrainedModel::new(spec, outcome.model);
    model.save(&options.out)?;
    let name = options
        .out
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let weights = adof_data::files::read_bytes(&options.out.join(WEIGHTS_FILE))?;
    let mut card = ModelCard::of_training(
        &model,
        TrainingRun {
            name: &name,
            sources: &options.data,
            files: file_count,
            split: &split,
            split_options: &split_options,
            config: &config,
            members: &outcome.members,
            training_seconds: outcome.seconds,
            baselines: &baselines,
        },
    )?;
    card.weights_blake3 = Some(weights_blake3(&weights));
    card.new_person = new_person;
    card.save(&options.out.join(CARD_FILE))?;
    loss_plot(&name, &outcome.members).save(&options.out.join(PLOT_FILE))?;
    let histories: Vec<String> = card
        .members
        .iter()
        .map(|m| {
            format!(
                "best epoch {} of {} ({:?})",
                m.best_epoch,
                m.epochs.len(),
                m.stop_reason
            )
        })
        .collect();
    println!(
        "{}: {} parameters, {}, {:.0} s",
        options.out.display(),
        card.parameters,
        histories.join("; "),
        card.training_seconds
    );
    if card.test.rows == 0 {
        // A fold of `adof crossval` holds no files out of its own training; the fold is
        // scored on what it left out afterwards.
        println!("held out: no files (nothing to score here)");
        return Ok(card);
    }
    println!(
        "held out ({} rows): L {:.3}  C1 {:.3}  C2 {:.3}   cardinal C1 {:.3} C2 {:.3}   static root L {:.3}",
        card.test.rows,
        card.test.loss,
        card.test.c1,
        card.test.c2,
        card.test_baselines.cardinal.c1,
        card.test_baselines.cardinal.c2,
        card.test_baselines.static_root.map_or(f64::NAN, |s| s.loss)
    );
    Ok(card)
}

fn loss_plot(name: &str, members: &[MemberRun]) -> LinePlot {
    let train_colour = RGBColor(31, 119, 180);
    let validation_colour = RGBColor(214, 39, 40);
    let several = members.len() > 1;
    let mut series = Vec::new();
    for (index, run) in members.iter().enumerate() {
        let line = |kind: &str, colour, value: fn(&EpochRecord) -> f64| Series {
            name: if several {
                format!("{kind} {index}")
            } else {
                kind.into()
            },
            points: run
                .epochs
                .iter()
                .map(|e| (e.epoch as f64, value(e)))
                .collect(),
            colour,
        };
        series.push(line("train", train_colour, |e| e.train_loss));
        series.push(line("validation", validation_colour, |e| e.validation_loss));
    }
    LinePlot {
        title: format!("{name}: loss v^T S^-1 v per epoch"),
        x_label: "epoch".into(),
        y_label: "mean loss".into(),
        series,
    }
}
