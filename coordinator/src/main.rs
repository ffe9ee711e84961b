//! `coordinator --agents N --graph FILE [...]` runs a scenario; `coordinator report RUN_DIR`,
//! `coordinator compare RUN_A RUN_B ... --out DIR` render runs. The same executable is the world
//! and every agent process (hidden subcommands `world` and `agent`), so one build serves a run.

use std::process::ExitCode;

use clap::Parser;
use coordinator::cli::{Cli, Command};
use tracing_subscriber::EnvFilter;

/// Every process of a run is this executable: one allocator for all of them.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn init_tracing() {
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn"));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
}

/// mimalloc backs its arenas with transparent huge pages where the kernel allows: every process
/// of a run would then fault in and zero 2 MB pages it barely uses (at 100 agents the kernel's
/// page clearing was the largest item of a profile). Small pages for this process and, inherited
/// through fork and exec, for every child. It runs from `.init_array`, before the Rust runtime's
/// first allocation creates mimalloc's first arena: from `main` it came too late for the
/// coordinator itself, whose first two pages were huge (13 ms of page clearing on every run).
extern "C" fn no_huge_pages() {
    // SAFETY: prctl with PR_SET_THP_DISABLE takes plain integers and touches no memory of ours.
    #[allow(unsafe_code)]
    unsafe {
        libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0);
    }
}

/// [`no_huge_pages`] as a constructor of priority 101 (the first one free for programs), so it
/// runs before mimalloc's own constructor and before `main`.
// SAFETY: a function pointer of the C constructor signature's compatible shape (glibc passes
// argc, argv and envp, which a no-argument `extern "C"` function ignores).
#[allow(unsafe_code)]
#[used]
#[link_section = ".init_array.00101"]
static NO_HUGE_PAGES: extern "C" fn() = no_huge_pages;

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_tracing();
    match cli.command {
        None => run(&cli),
        Some(Command::Report { run_dir, out }) => render(&run_dir, out),
        Some(Command::Compare { runs, out }) => match report::compare(&runs, &out) {
            Ok(paths) => {
                println!("compare: {}", paths.html.display());
                ExitCode::SUCCESS
            }
            Err(e) => fail("compare", &e),
        },
        Some(Command::Bench(args)) => match coordinator::bench::run(&args) {
            Ok(table) => {
                print!("{table}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("coordinator bench: {e}");
                ExitCode::from(e.exit_code())
            }
        },
        Some(Command::Conditions(args)) => match coordinator::conditions::run(&args) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("coordinator conditions: {e}");
                ExitCode::from(2)
            }
        },
        Some(Command::Sweep(args)) => match coordinator::sweep::run(&args) {
            Ok((_, table)) => {
                print!("{table}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("coordinator sweep: {e}");
                ExitCode::from(2)
            }
        },
        Some(Command::Clean) => clean(),
        Some(Command::Launcher(args)) => launcher(&args),
        Some(Command::World { scenario, prefix, root, zenoh }) => {
            let _span = tracing::info_span!("world").entered();
            swarm_msgs::supervisor::set_process_name("swarm-world");
            swarm_msgs::supervisor::batch_scheduling();
            if let Err(e) = swarm_msgs::supervisor::bind_to_supervisor() {
                return child_exit("world", 4, &e);
            }
            match world::run(&world::WorldArgs { scenario, prefix, root, zenoh }) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => child_exit("world", e.exit_code() as u8, &e),
            }
        }
        Some(Command::Agent { scenario, prefix, root, zenoh, id, rejoin }) => {
            let _span = tracing::info_span!("agent", id).entered();
            swarm_msgs::supervisor::set_process_name(&format!("swarm-agent-{id}"));
            swarm_msgs::supervisor::batch_scheduling();
            if let Err(e) = swarm_msgs::supervisor::bind_to_supervisor() {
                return child_exit(&format!("agent {id}"), 4, &e);
            }
            match agent::run(&agent::AgentArgs { scenario, prefix, root, id, rejoin, zenoh }) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => child_exit(&format!("agent {id}"), e.exit_code() as u8, &e),
            }
        }
    }
}

#[cfg(feature = "zenoh")]
fn launcher(args: &coordinator::cli::LauncherArgs) -> ExitCode {
    let _span = tracing::info_span!("launcher", name = %args.name).entered();
    match coordinator::launcher::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("coordinator launcher: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(not(feature = "zenoh"))]
fn launcher(_: &coordinator::cli::LauncherArgs) -> ExitCode {
    eprintln!("coordinator launcher: {}", swarm_transport::NO_ZENOH);
    ExitCode::from(2)
}

fn run(cli: &Cli) -> ExitCode {
    let _span = tracing::info_span!("coordinator").entered();
    match coordinator::run(&cli.run) {
        Ok(outcome) => {
            if !cli.run.quiet {
                print!("{}", outcome.table);
                println!("outputs: {}", outcome.out_dir.display());
            }
            // 0 completed, 3 degraded (summary.json status and faults.outcome).
            ExitCode::from(outcome.summary.outcome().exit_code())
        }
        Err(e) => {
            eprintln!("coordinator: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `coordinator clean`: one line per run of this user found in shared memory.
fn clean() -> ExitCode {
    print!("{}", coordinator::clean::run());
    ExitCode::SUCCESS
}

fn render(run_dir: &std::path::Path, out: Option<std::path::PathBuf>) -> ExitCode {
    let options = report::Options { out_dir: out, ..report::Options::default() };
    match report::render(run_dir, &options) {
        Ok(paths) => {
            println!("report: {}", paths.html.display());
            ExitCode::SUCCESS
        }
        Err(e) => fail("report", &e),
    }
}

fn fail(what: &str, e: &dyn std::fmt::Display) -> ExitCode {
    eprintln!("coordinator {what}: {e}");
    ExitCode::from(swarm_record::Outcome::BadInput.exit_code())
}

/// A child stopped by the coordinator (or Ctrl-C) exits 130 quietly; anything else says why.
fn child_exit(who: &str, code: u8, e: &dyn std::fmt::Display) -> ExitCode {
    if code != 130 {
        eprintln!("{who}: {e}");
    }
    ExitCode::from(code)
}
