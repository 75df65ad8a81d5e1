//! Seeded batch episodes of simulated users, run from another program.
//!
//! Headless batch evaluation from another program: simulated experts solve a few seeded
//! layouts with the study's standard control (option 2) and with adaptive buttons driven by
//! the oracle (option 4, the user's own intention as the first DoF), stepped in lockstep
//! in one app per worker thread; no window, no model, no GPU.
//! `cargo run --release --example batch_episodes`.

use adof_eval::{AdaptiveSource, EpisodeSpec, ModelLibrary, RunSettings, run_episodes};
use adof_gripper::ControlOption;
use adof_sim::Completion;
use adof_users::UserProfile;

fn main() -> Result<(), rayon::ThreadPoolBuildError> {
    let seeds = 1..=4;
    let specs: Vec<EpisodeSpec> = [ControlOption::CardinalPairs, ControlOption::AdaptiveButtons]
        .into_iter()
        .flat_map(|option| {
            seeds.clone().map(move |seed| EpisodeSpec {
                option,
                user: UserProfile::expert(),
                seed,
                spikes: false,
                time_limit_s: 300.0,
                source: AdaptiveSource::Oracle,
                completion: Completion::default(),
                update_policy: adof_core::UpdatePolicy::default(),
                person: None,
                learned_intent: None,
                persons_task: false,
            })
        })
        .collect();
    let (results, _) = run_episodes(
        &specs,
        RunSettings::default(),
        &ModelLibrary::default(),
        &|_| {},
    )?;
    println!("option  seed  done   time s  mode switches");
    for result in &results {
        println!(
            "{:>6}  {:>4}  {:<5}  {:>6.1}  {:>13}",
            result.option, result.seed, result.success, result.time_s, result.mode_switches
        );
    }
    Ok(())
}
