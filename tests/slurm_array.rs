//! The SLURM scripts (`scripts/slurm/`) on a real SLURM: a single-node cluster on localhost
//! (Debian 12's `slurm-wlm`: slurmctld + slurmd, with a munged of its own) configured and
//! kept under a temp dir. `submit.sh` submits a small sweep as a 4-task shard array plus the
//! merge; the merged table must equal an unsharded sweep of the same arguments. Then one
//! shard's journal is cut mid-line as by a kill, that array task alone is resubmitted: it
//! must resume (1 impact from its journal, 1 run now) and the merge give the same table again.
//! Without SLURM (or not as root: slurmd starts jobs as their user) it prints SKIP and passes,
//! unless `WALLIMPACT_REQUIRE_SLURM=1` (CI), where that is a failure.

use std::io::Write;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};
use wallimpact::model::table::Table;

/// The node's name in slurm.conf (slurmd is told it with -N, whatever the host is called).
const NODE: &str = "localhost";
/// 4 speeds × 2 angles × 1 spin × 1 seed = 8 impacts, 2 per shard; 60 APIs, no extra
/// readings: each impact takes well under a second.
const SWEEP: [&str; 10] =
    ["--speeds", "2,4,6,8", "--angles-deg", "30,90", "--spins-y", "0", "--apis", "60", "--seeds", "1"];
const SHARDS: usize = 4;
/// For the daemons to come up, and for each submission to finish.
const TIMEOUT: Duration = Duration::from_secs(240);
/// Job states after which a job does not change any more.
const TERMINAL: [&str; 9] =
    ["COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE", "PREEMPTED"];

fn say(msg: &str) {
    // written to the stream itself: the harness captures eprintln! of passing tests
    let _ = writeln!(std::io::stderr(), "{msg}");
}

fn on_path(cmd: &str) -> bool {
    Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {cmd} >/dev/null 2>&1"))
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn stdout_of(prog: &str, args: &[&str]) -> Option<String> {
    let o = Command::new(prog).args(args).output().ok()?;
    o.status.success().then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// What this machine lacks to run the cluster, empty when nothing.
fn missing() -> Vec<String> {
    let mut m: Vec<String> = ["slurmctld", "slurmd", "sbatch", "scontrol", "scancel", "munged", "bash"]
        .iter()
        .filter(|c| !on_path(c))
        .map(|c| c.to_string())
        .collect();
    if stdout_of("id", &["-u"]).as_deref() != Some("0") {
        m.push("root (slurmd starts the jobs as their user)".into());
    }
    m
}

fn values(t: &Table) -> String {
    // Everything but creation time and the command line (which names different files), as
    // tests/sweep_cli.rs compares.
    let mut v: serde_json::Value = serde_json::from_slice(&t.to_json_vec()).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("created_utc");
    o.remove("generator");
    o.remove("notes");
    v.to_string()
}

/// `KEY=value` of a `scontrol -o` line.
fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace().find_map(|t| t.strip_prefix(key)?.strip_prefix('='))
}

/// This machine as slurmd sees it (`slurmd -C`: CPUs, boards, sockets, cores, threads,
/// memory), renamed to NODE; CPUs from the standard library if slurmd cannot tell.
fn node_line() -> String {
    let keys = ["CPUs", "Boards", "SocketsPerBoard", "CoresPerSocket", "ThreadsPerCore", "RealMemory"];
    let hw = stdout_of("slurmd", &["-C"]).unwrap_or_default();
    let first = hw.lines().next().unwrap_or("");
    let mut parts: Vec<String> = keys.iter().filter_map(|k| field(first, k).map(|v| format!("{k}={v}"))).collect();
    if field(first, "CPUs").is_none() {
        let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        parts = vec![format!("CPUs={cpus}"), "RealMemory=1000".into()];
    }
    format!("NodeName={NODE} NodeAddr=127.0.0.1 {} State=UNKNOWN", parts.join(" "))
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn slurm_conf(dir: &Path, user: &str) -> String {
    let d = dir.display();
    let (ctld_port, slurmd_port) = (free_port(), free_port());
    format!(
        "# single-node test cluster of tests/slurm_array.rs
ClusterName=wallimpact-test
SlurmctldHost=localhost
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser={user}
SlurmdUser={user}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={d}/run/munge.socket
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/run/slurmctld.pid
SlurmdPidFile={d}/run/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
# a merge whose array failed is cancelled, not left pending forever
DependencyParameters=kill_invalid_depend
{}
PartitionName=test Nodes={NODE} Default=YES MaxTime=INFINITE State=UP
",
        node_line()
    )
}

/// The running cluster; dropping it (also when the test panics) cancels the jobs and stops
/// the daemons.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
    jobs: Vec<String>,
}

impl Cluster {
    fn new(dir: PathBuf) -> Cluster {
        let conf = dir.join("slurm.conf");
        Cluster { dir, conf, daemons: Vec::new(), jobs: Vec::new() }
    }

    fn start(&mut self) {
        let dir = self.dir.clone();
        for sub in ["run", "state", "spool", "log", "jobs", "munge"] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        // munged wants its socket's directories searchable by all and its key private.
        for (sub, mode) in [("", 0o755), ("run", 0o755), ("munge", 0o700)] {
            std::fs::set_permissions(dir.join(sub), std::fs::Permissions::from_mode(mode)).unwrap();
        }
        let key = dir.join("munge/munge.key");
        let mut bytes = vec![0u8; 1024];
        std::io::Read::read_exact(&mut std::fs::File::open("/dev/urandom").unwrap(), &mut bytes).unwrap();
        std::fs::write(&key, &bytes).unwrap();
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600)).unwrap();
        let user = stdout_of("id", &["-un"]).expect("id -un");
        std::fs::write(&self.conf, slurm_conf(&dir, &user)).unwrap();

        // Our own munged on our own socket: a system munged (if the package started one)
        // is neither needed nor disturbed.
        let mut munged = Command::new("munged");
        munged.arg("--foreground").arg("--force");
        for (opt, path) in [
            ("--socket", "run/munge.socket"),
            ("--key-file", "munge/munge.key"),
            ("--pid-file", "run/munged.pid"),
            ("--log-file", "log/munged.log"),
            ("--seed-file", "munge/munged.seed"),
        ] {
            munged.arg(format!("{opt}={}", dir.join(path).display()));
        }
        self.spawn("munged", munged);
        self.wait_for("munged's socket", |_| dir.join("run/munge.socket").exists());

        let mut ctld = Command::new("slurmctld");
        ctld.arg("-D").arg("-f").arg(&self.conf);
        self.spawn("slurmctld", ctld);
        let mut slurmd = Command::new("slurmd");
        slurmd.arg("-D").arg("-f").arg(&self.conf).args(["-N", NODE]);
        self.spawn("slurmd", slurmd);
        self.wait_for("the node to be idle", |c| {
            let o = c.cmd("scontrol").args(["-o", "show", "node", NODE]).output().unwrap();
            field(&String::from_utf8_lossy(&o.stdout), "State").is_some_and(|s| s.starts_with("IDLE"))
        });
    }

    /// `prog` with SLURM_CONF pointing at this cluster and none of the caller's SLURM, sbatch
    /// or script settings (the test may itself run inside a SLURM job).
    fn cmd(&self, prog: &str) -> Command {
        let mut c = Command::new(prog);
        for (k, _) in std::env::vars_os() {
            let k = k.to_string_lossy().into_owned();
            if ["SLURM_", "SBATCH_", "SALLOC_", "SRUN_", "WALLIMPACT_"].iter().any(|p| k.starts_with(p)) {
                c.env_remove(&k);
            }
        }
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn spawn(&mut self, name: &'static str, mut c: Command) {
        let out = std::fs::File::create(self.dir.join(format!("log/{name}.out"))).unwrap();
        let child = c
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(out.try_clone().unwrap())
            .stderr(out)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
        self.daemons.push((name, child));
    }

    /// Polls `ready` until it holds; fails with the logs on a timeout or a daemon's exit.
    fn wait_for(&mut self, what: &str, mut ready: impl FnMut(&Cluster) -> bool) {
        let t0 = Instant::now();
        while !ready(self) {
            let exited = self.daemons.iter_mut().find_map(|(name, child)| Some((*name, child.try_wait().ok()??)));
            if let Some((name, status)) = exited {
                self.fail(&format!("{name} exited ({status}) while waiting for {what}"));
            }
            if t0.elapsed() > TIMEOUT {
                self.fail(&format!("timed out after {TIMEOUT:?} waiting for {what}"));
            }
            std::thread::sleep(Duration::from_millis(250));
        }
    }

    /// Runs scripts/slurm/submit.sh; returns (array job id, merge job id).
    fn submit(&mut self, args: &[&str]) -> (String, String) {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm/submit.sh");
        let o = self
            .cmd("bash")
            .arg(script)
            .args(args)
            .env("WALLIMPACT_DEM", env!("CARGO_BIN_EXE_wallimpact-dem"))
            .current_dir(&self.dir)
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        let id = |key: &str| out.lines().find_map(|l| l.strip_prefix(key)).map(str::to_string);
        let (array, merge) = match (o.status.success(), id("ARRAY_JOB_ID="), id("MERGE_JOB_ID=")) {
            (true, Some(a), Some(m)) => (a, m),
            _ => self.fail(&format!("submit.sh failed: {}\n{out}{}", o.status, String::from_utf8_lossy(&o.stderr))),
        };
        self.jobs.extend([array.clone(), merge.clone()]);
        (array, merge)
    }

    /// Waits until every job (every array task) of `id` is in a terminal state; returns
    /// their `scontrol -o show job` lines.
    fn wait_job(&mut self, id: &str) -> Vec<String> {
        let mut lines = Vec::new();
        self.wait_for(&format!("job {id} to finish"), |c| {
            let o = c.cmd("scontrol").args(["-o", "show", "job", id]).output().unwrap();
            lines = String::from_utf8_lossy(&o.stdout).lines().map(str::to_string).collect();
            !lines.is_empty() && lines.iter().all(|l| field(l, "JobState").is_some_and(|s| TERMINAL.contains(&s)))
        });
        lines
    }

    /// Fails unless every line is a completed job with exit code 0.
    fn require_completed(&self, what: &str, lines: &[String], count: usize) {
        let ok = |l: &String| field(l, "JobState") == Some("COMPLETED") && field(l, "ExitCode") == Some("0:0");
        if lines.len() != count || !lines.iter().all(ok) {
            self.fail(&format!("{what}: expected {count} completed job(s) with exit 0:\n{}", lines.join("\n")));
        }
    }

    fn job_log(&self, name: &str) -> String {
        std::fs::read_to_string(self.dir.join("jobs").join(name)).unwrap_or_else(|e| self.fail(&format!("{name}: {e}")))
    }

    /// The daemons' logs and every job output file, for a failure message.
    fn logs(&self) -> String {
        let mut s = String::new();
        let mut files: Vec<PathBuf> = ["log", "jobs"]
            .iter()
            .flat_map(|d| std::fs::read_dir(self.dir.join(d)).into_iter().flatten().flatten().map(|e| e.path()))
            .collect();
        files.sort();
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(60).collect();
            s += &format!("\n==== {} (last {} lines)\n", f.display(), tail.len());
            for l in tail.iter().rev() {
                s += l;
                s.push('\n');
            }
        }
        s
    }

    fn fail(&self, msg: &str) -> ! {
        panic!("{msg}\n---- SLURM logs of {}:{}", self.dir.display(), self.logs())
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.jobs.is_empty() {
            let _ = self.cmd("scancel").args(&self.jobs).stderr(Stdio::null()).status();
        }
        // slurmd, slurmctld, munged: SIGTERM for a clean shutdown, SIGKILL after 10 s
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            let t0 = Instant::now();
            while matches!(child.try_wait(), Ok(None)) && t0.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(100));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        if std::thread::panicking() {
            say(&format!("slurm_array: kept {} for inspection", self.dir.display()));
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

#[test]
fn shard_array_and_merge_on_a_local_slurm_equal_the_unsharded_sweep() {
    let require = std::env::var("WALLIMPACT_REQUIRE_SLURM").is_ok_and(|v| v == "1");
    let missing = missing();
    if !missing.is_empty() {
        let msg = format!(
            "missing: {}. Install with `apt-get install --no-install-recommends slurm-wlm munge` and run as root",
            missing.join(", ")
        );
        if require {
            panic!("WALLIMPACT_REQUIRE_SLURM=1 and SLURM is not usable: {msg}");
        }
        say(&format!("SKIP shard_array_and_merge_on_a_local_slurm_equal_the_unsharded_sweep: {msg}"));
        return;
    }

    // munged's socket path must fit a sockaddr_un (108 bytes): /tmp if TMPDIR is long.
    let tmp = Some(std::env::temp_dir()).filter(|t| t.as_os_str().len() <= 60).unwrap_or_else(|| "/tmp".into());
    let dir = tmp.join(format!("wallimpact-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let whole = dir.join("whole.json");
    let sharded = dir.join("sharded.json");
    let mut c = Cluster::new(dir.clone());
    let t0 = Instant::now();
    c.start();
    say(&format!("slurm_array: cluster up in {:.1} s", t0.elapsed().as_secs_f64()));

    let o: Output = Command::new(env!("CARGO_BIN_EXE_wallimpact-dem"))
        .arg("sweep")
        .args(SWEEP)
        .args(["--threads", "1", "--quiet", "--out"])
        .arg(&whole)
        .output()
        .unwrap();
    assert!(o.status.success(), "unsharded sweep: {}", String::from_utf8_lossy(&o.stderr));
    let t_whole = values(&Table::load(&whole).unwrap());

    // submit.sh's options, then the sweep's; the job logs go to DIR/jobs (it runs in DIR).
    let submit_args = |extra: &[&str]| -> Vec<String> {
        let shards = SHARDS.to_string();
        let own = ["--shards", &shards, "--cpus-per-task", "1", "--time", "00:10:00", "--logs", "jobs", "--out"];
        let mut a: Vec<String> = own.iter().map(|s| s.to_string()).collect();
        a.push(sharded.to_str().unwrap().to_string());
        a.extend(extra.iter().chain(&["--"]).chain(&SWEEP).map(|s| s.to_string()));
        a
    };

    // The whole array, then the merge after it.
    let t1 = Instant::now();
    let args = submit_args(&[]);
    let (array, merge) = c.submit(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let tasks = c.wait_job(&array);
    c.require_completed("shard array", &tasks, SHARDS);
    let m = c.wait_job(&merge);
    c.require_completed("merge", &m, 1);
    say(&format!("slurm_array: {SHARDS}-task array + merge done in {:.1} s", t1.elapsed().as_secs_f64()));
    for k in 1..=SHARDS {
        let log = c.job_log(&format!("wallimpact-sharded-{array}_{k}.out"));
        if !(log.contains(&format!("shard {k}/{SHARDS} done"))
            && log.contains("(0 resumed")
            && log.contains("2 run now"))
        {
            c.fail(&format!("task {k} did not run its 2 impacts of shard {k}/{SHARDS}:\n{log}"));
        }
    }
    let merged = Table::load(&sharded).unwrap_or_else(|e| c.fail(&format!("merged table: {e}")));
    assert_eq!(values(&merged), t_whole, "the merged SLURM shards differ from the unsharded sweep");

    // A task killed mid-write: its journal's last line is cut. Resubmitted alone, it resumes.
    let journal = dir.join(format!("sharded.json.shard-3-of-{SHARDS}.journal.jsonl"));
    let text = std::fs::read_to_string(&journal).unwrap();
    std::fs::write(&journal, &text[..text.len() - 20]).unwrap();
    std::fs::remove_file(&sharded).unwrap();
    let t2 = Instant::now();
    let args = submit_args(&["--tasks", "3"]);
    let (array, merge) = c.submit(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let tasks = c.wait_job(&array);
    c.require_completed("resubmitted task 3", &tasks, 1);
    let m = c.wait_job(&merge);
    c.require_completed("second merge", &m, 1);
    say(&format!("slurm_array: resubmitted task + merge done in {:.1} s", t2.elapsed().as_secs_f64()));
    let log = c.job_log(&format!("wallimpact-sharded-{array}_3.out"));
    if !(log.contains("(1 resumed") && log.contains("1 run now")) {
        c.fail(&format!("the resubmitted task 3 did not resume its journal:\n{log}"));
    }
    let merged = Table::load(&sharded).unwrap_or_else(|e| c.fail(&format!("merged table after the resume: {e}")));
    assert_eq!(values(&merged), t_whole, "the merge after the resumed task differs from the unsharded sweep");
}
