//! A DoF source backed by a covariance model, with its fallbacks.
//!
//! [`ModelSource`]: a [`DofSource`] backed by a covariance model. When its input has
//! changed and no request is in flight it starts one (on the `AsyncComputeTaskPool`,
//! inline, or in the app's [`InferenceQueue`] for one batched forward pass of all scenes);
//! each poll takes a finished prediction without waiting and hands it on as a complete
//! DoF set. Inline and batched requests start only when their result is used at once
//! ([`SourceInput::applies_now`]); background ones also while the user presses, so the
//! set of the latest input is waiting when the user lets go. Any failure (a bad output, a
//! failed task, an input that does not fit) makes it fall back to cardinal DoFs for good,
//! with a notice.

use std::collections::VecDeque;
use std::panic::AssertUnwindSafe;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use adof_core::{CompleteDofSet, cardinal};
use adof_gripper::{DofSource, SourceInput};
use adof_learn::ModelInput;
use bevy::prelude::{Reflect, ReflectDefault, ReflectResource, Resource};
use bevy::tasks::{AsyncComputeTaskPool, Task, TaskPool, block_on, poll_once};

use crate::error::PredictionError;
use crate::predictor::{Prediction, Predictor};
use crate::queue::{InferenceQueue, Ticket};

/// How many of the latest updates [`SourceStatistics`] keeps samples of (at 30 updates a
/// second, about five and a half minutes).
pub const KEPT_SAMPLES: usize = 10_000;

/// Figures of a model source, shared with whoever holds a [`SourceStats`] handle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SourceStatistics {
    /// Requests started.
    pub requests: u64,
    /// Predictions handed on as DoF sets.
    pub updates: u64,
    /// For each of the latest [`KEPT_SAMPLES`] updates (older ones are dropped, so a long
    /// session's memory stays bounded): time from the observation's capture (or the
    /// state's poll) to the step that handed the DoFs on.
    pub latencies: VecDeque<Duration>,
    /// For the same updates: polls from the request to the hand-over (the control plugin
    /// polls early in the frame, in each fixed step and at the end of the frame).
    pub polls_waited: VecDeque<u32>,
    /// The latest eigenvalues (weights of the DoFs, largest first).
    pub eigenvalues: Vec<f64>,
}

impl SourceStatistics {
    /// Counts an update's latency and polls, dropping the oldest sample past
    /// [`KEPT_SAMPLES`].
    pub fn record(&mut self, latency: Duration, polls: u32) {
        if self.latencies.len() == KEPT_SAMPLES {
            self.latencies.pop_front();
            self.polls_waited.pop_front();
        }
        self.latencies.push_back(latency);
        self.polls_waited.push_back(polls);
    }

    /// The samples of the last `updates` updates (fewer where older ones were dropped):
    /// latencies and polls waited.
    pub fn latest(&self, updates: u64) -> (Vec<Duration>, Vec<u32>) {
        let kept =
            usize::try_from(updates).map_or(self.latencies.len(), |n| n.min(self.latencies.len()));
        let from = self.latencies.len() - kept;
        (
            self.latencies.range(from..).copied().collect(),
            self.polls_waited.range(from..).copied().collect(),
        )
    }
}

/// A shared handle on a source's [`SourceStatistics`].
pub type SourceStats = Arc<Mutex<SourceStatistics>>;

/// Where the model runs (a resource of [`crate::InferPlugin`] for the scene models).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Default, Reflect)]
#[reflect(Resource, Default, Debug, PartialEq)]
pub enum InferenceMode {
    /// On the async compute pool; a result is taken at a later poll (the frame never
    /// waits). For the app.
    #[default]
    Background,
    /// Inside the poll, which returns the new DoFs at once: slower frames, but the same
    /// DoFs at the same steps whatever the machine (determinism tests, the headless study).
    Inline,
    /// In the app's [`InferenceQueue`]: the requests of all scenes of a fixed step run in
    /// one forward pass in [`adof_gripper::ControlSystems::SourceWork`], and the step's
    /// second poll hands the DoFs on, so the same DoFs reach the same steps as inline
    /// (batch evaluation). A source without a queue runs each request inline.
    Batched,
}

/// A prediction in flight or already made.
enum Pending {
    Task(Task<Prediction>),
    Queued(Ticket),
    Ready(Prediction),
}

/// A request in flight.
struct Request {
    pending: Pending,
    captured: Instant,
    polls: u32,
}

/// Runs the predictor; a panic becomes an error.
fn predict(predictor: &dyn Predictor, input: &ModelInput) -> Prediction {
    let run = std::panic::catch_unwind(AssertUnwindSafe(|| predictor.predict(input)));
    Prediction {
        result: match run {
            Ok(result) => result.map_err(PredictionError::from),
            Err(_) => Err(PredictionError::Panicked),
        },
    }
}

/// A DoF source that runs a [`Predictor`] off the main thread.
pub struct ModelSource {
    predictor: Arc<dyn Predictor>,
    mode: InferenceMode,
    queue: Option<InferenceQueue>,
    request: Option<Request>,
    last_input: Option<ModelInput>,
    last_revision: u64,
    failure: Option<PredictionError>,
    notices: VecDeque<String>,
    stats: SourceStats,
}

impl ModelSource {
    /// A source for `predictor`, running in the background.
    pub fn new(predictor: Arc<dyn Predictor>) -> Self {
        Self {
            predictor,
            mode: InferenceMode::Background,
            queue: None,
            request: None,
            last_input: None,
            last_revision: 0,
            failure: None,
            notices: VecDeque::new(),
            stats: SourceStats::default(),
        }
    }

    /// The same source running its model in `mode`.
    pub fn with_mode(mut self, mode: InferenceMode) -> Self {
        self.mode = mode;
        self
    }

    /// The same source queueing its requests in `queue` ([`InferenceMode::Batched`]).
    pub fn with_queue(mut self, queue: InferenceQueue) -> Self {
        self.mode = InferenceMode::Batched;
        self.queue = Some(queue);
        self
    }

    /// A handle on its figures (keep it before boxing the source).
    pub fn stats(&self) -> SourceStats {
        self.stats.clone()
    }

    /// Why it fell back to cardinal DoFs, if it did.
    pub fn failure(&self) -> Option<&PredictionError> {
        self.failure.as_ref()
    }

    /// Whether a request is in flight.
    pub fn is_busy(&self) -> bool {
        self.request.is_some()
    }

    /// The model's input for this step, when it differs from the last one sent.
    fn next_input(&mut self, input: &SourceInput) -> Result<Option<ModelInput>, PredictionError> {
        let next = match self.predictor.image_size() {
            Some(size) => {
                let Some(observation) = input.observation else {
                    return Err(PredictionError::NoObservation);
                };
                if observation.revision == 0 || observation.revision == self.last_revision {
                    return Ok(None);
                }
                if observation.image.size != size {
                    return Err(PredictionError::ImageSize {
                        model: size,
                        source_name: observation.source.name().to_string(),
                        drawn: observation.image.size,
                    });
                }
                self.last_revision = observation.revision;
                let fingers = f64::from(input.state.fingers);
                // An unchanged picture keeps its `Arc` (`GripperObservation::replace`), which
                // goes to the model again, so it reuses its encoding when only the fingers
                // moved.
                let image = observation.image.clone();
                return Ok(match &self.last_input {
                    Some(ModelInput::Image {
                        image: last_image,
                        fingers: last,
                    }) if Arc::ptr_eq(last_image, &image) => {
                        (*last != fingers).then_some(ModelInput::Image { image, fingers })
                    }
                    _ => Some(ModelInput::Image { image, fingers }),
                });
            }
            None => {
                // The command does not enter the features: a state differs by its poses.
                let mut row = input.state.to_reference_row();
                row.command = [0.0; 4];
                ModelInput::State(row)
            }
        };
        Ok((self.last_input.as_ref() != Some(&next)).then_some(next))
    }

    fn start(&mut self, input: ModelInput, captured: Instant) {
        let pending = match (self.mode, &self.queue) {
            (InferenceMode::Batched, Some(queue)) => {
                Pending::Queued(queue.submit(self.predictor.clone(), input.clone()))
            }
            (InferenceMode::Inline | InferenceMode::Batched, _) => {
                Pending::Ready(predict(self.predictor.as_ref(), &input))
            }
            (InferenceMode::Background, _) => {
                let predictor = self.predictor.clone();
                let sent = input.clone();
                let pool = AsyncComputeTaskPool::get_or_init(TaskPool::default);
                Pending::Task(pool.spawn(async move { predict(predictor.as_ref(), &sent) }))
            }
        };
        self.last_input = Some(input);
        self.request = Some(Request {
            pending,
            captured,
            polls: 0,
        });
        self.lock().requests += 1;
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, SourceStatistics> {
        self.stats.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Falls back to cardinal DoFs for good and says why.
    fn fail(&mut self, reason: PredictionError) -> Option<CompleteDofSet> {
        self.notices
            .push_back(format!("{reason}; falling back to cardinal DoFs"));
        self.failure = Some(reason);
        self.request = None;
        Some(cardinal::planar_gripper())
    }

    /// The finished request's DoF set, if one finished (never waits).
    fn collect(&mut self) -> Option<Result<CompleteDofSet, PredictionError>> {
        let request = self.request.as_mut()?;
        request.polls += 1;
        match &mut request.pending {
            Pending::Task(task) => {
                let prediction = block_on(poll_once(task))?;
                request.pending = Pending::Ready(prediction);
            }
            Pending::Queued(ticket) => request.pending = Pending::Ready(ticket.take()?),
            Pending::Ready(_) => {}
        }
        let request = self.request.take()?;
        let Pending::Ready(prediction) = request.pending else {
            return None;
        };
        Some(prediction.result.inspect(|set| {
            let mut stats = self.lock();
            stats.updates += 1;
            stats.record(request.captured.elapsed(), request.polls);
            stats.eigenvalues = set.weights().iter().copied().collect();
        }))
    }
}

impl DofSource<SourceInput<'_>> for ModelSource {
    fn name(&self) -> String {
        match &self.failure {
            Some(_) => format!("cardinal (model {} failed)", self.predictor.name()),
            None => format!("model {}", self.predictor.name()),
        }
    }

    fn poll(&mut self, input: &SourceInput) -> Option<CompleteDofSet> {
        if self.failure.is_some() {
            return None;
        }
        let mut finished = self.collect();
        // Background work runs ahead of use; inline and batched work only when used.
        let wanted = input.applies_now || self.mode == InferenceMode::Background;
        if self.request.is_none() && wanted {
            match self.next_input(input) {
                Ok(Some(next)) => {
                    let captured = input
                        .observation
                        .filter(|_| self.predictor.image_size().is_some());
                    self.start(next, captured.map_or_else(Instant::now, |o| o.captured));
                    if self.mode != InferenceMode::Background {
                        finished = self.collect();
                    }
                }
                Ok(None) => {}
                Err(reason) => return self.fail(reason),
            }
        }
        match finished {
            Some(Ok(set)) => Some(set),
            Some(Err(reason)) => self.fail(reason),
            None => None,
        }
    }

    fn take_notice(&mut self) -> Option<String> {
        self.notices.pop_front()
    }
}

/// A source that could not be made (e.g. a missing model): cardinal DoFs and one notice.
#[derive(Debug, Clone)]
pub struct FallbackSource {
    reason: String,
    told: bool,
    sent: bool,
}

impl FallbackSource {
    /// A fallback because of `reason`.
    pub fn new(reason: impl Into<String>) -> Self {
        Self {
            reason: reason.into(),
            told: false,
            sent: false,
        }
    }
}

impl DofSource<SourceInput<'_>> for FallbackSource {
    fn name(&self) -> String {
        "cardinal (no model)".into()
    }

    fn poll(&mut self, _input: &SourceInput) -> Option<CompleteDofSet> {
        (!std::mem::replace(&mut self.sent, true)).then(cardinal::planar_gripper)
    }

    fn take_notice(&mut self) -> Option<String> {
        (!std::mem::replace(&mut self.told, true))
            .then(|| format!("{}; falling back to cardinal DoFs", self.reason))
    }
}
