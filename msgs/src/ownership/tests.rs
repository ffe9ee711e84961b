use super::*;
use iceoryx2::prelude::ipc;

fn prefix(tag: &str) -> String {
    format!("to{tag}{}_", std::process::id())
}

fn touch(path: &Path) {
    std::fs::write(path, b"canary").expect("write canary");
}

/// A run with one node and one service, so iceoryx2 puts segments under the prefix.
fn with_a_service(lock: &RunLock) {
    let cfg = crate::run_config(&lock.record().prefix, lock.root()).expect("config");
    let node = crate::create_node::<ipc::Service>(&cfg, "t").expect("node");
    let name = iceoryx2::prelude::ServiceName::new("agent/1/command").expect("name");
    let _svc = node.service_builder(&name).publish_subscribe::<crate::Command>().open_or_create().expect("svc");
    assert!(!segments(&lock.record().prefix).is_empty(), "iceoryx2 made no segment of the prefix");
    assert!(lock.restrict_modes() >= 1, "the global management segment is created 0666");
    for (name, meta) in segments(&lock.record().prefix).into_iter().filter(|(n, _)| !lock.record().pre_existing.contains(n)) {
        assert_eq!(meta.mode() & 0o077, 0, "{name} is accessible to others");
    }
}

#[test]
fn segment_names_are_matched_by_structure_not_substring() {
    let hex = "0354a209029e7d094a819e2d4030ea331e6caaf0";
    assert!(is_segment_of(&format!("a{hex}_1.data"), "a"));
    assert!(!is_segment_of(&format!("ab{hex}_1.data"), "a"), "a longer prefix is another run");
    assert!(!is_segment_of(&format!("xa{hex}_1.data"), "a"));
    assert!(!is_segment_of("acanary_data", "a"));
    assert!(!is_segment_of(&format!("a{hex}"), "a"));
}

#[test]
fn a_run_removes_what_it_made_and_nothing_else() {
    let p = prefix("a");
    let canaries = [
        Path::new(SHM_DIR).join(format!("canary_{p}data")),
        Path::new(SHM_DIR).join(format!("{p}canary")),
        Path::new(SHM_DIR).join(format!("{p}0354a209029e7d094a819e2d4030ea331e6caaf0_old.data")),
    ];
    for c in &canaries {
        touch(c);
    }
    let lock = RunLock::acquire(&p, None).expect("acquire");
    let root = lock.root().to_path_buf();
    check_private_dir(&root, euid()).expect("a private root");
    with_a_service(&lock);
    assert!(lock.release() > 1);
    assert!(!root.exists());
    for c in &canaries {
        assert!(c.exists(), "{} was removed", c.display());
        std::fs::remove_file(c).expect("remove canary");
    }
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
}

#[test]
fn a_live_prefix_is_refused_and_a_dead_one_is_taken_over() {
    let p = prefix("b");
    let first = RunLock::acquire(&p, Some(Path::new("/tmp/first"))).expect("first");
    match RunLock::acquire(&p, None) {
        Err(OwnershipError::InUse { pid, out, .. }) => {
            assert_eq!(pid, std::process::id());
            assert_eq!(out, "/tmp/first");
        }
        other => panic!("expected InUse, got {other:?}"),
    }
    with_a_service(&first);
    let root = first.root().to_path_buf();
    // A crashed run: its lock is released (the fd closed) but nothing was removed.
    drop(first);
    assert!(root.exists() && !segments(&p).is_empty());
    let second = RunLock::acquire(&p, None).expect("a dead run's prefix can be taken");
    assert!(!root.exists(), "the dead run's root is removed");
    assert!(segments(&p).is_empty(), "the dead run's segments are removed");
    second.release();
    assert!(leftovers(&p).is_empty(), "{:?}", leftovers(&p));
}

#[test]
fn clean_lists_live_runs_and_removes_dead_ones() {
    let (live, dead) = (prefix("c"), prefix("d"));
    let live_lock = RunLock::acquire(&live, None).expect("live");
    let dead_lock = RunLock::acquire(&dead, None).expect("dead");
    with_a_service(&dead_lock);
    drop(dead_lock);
    let found = clean_dead_runs();
    let of = |p: &str| found.iter().find(|f| f.record.as_ref().is_some_and(|r| r.prefix == p)).cloned();
    assert!(of(&live).expect("live run listed").alive);
    let d = of(&dead).expect("dead run listed");
    assert!(!d.alive && d.removed > 1);
    assert!(leftovers(&dead).is_empty(), "{:?}", leftovers(&dead));
    assert!(lock_path(&live).exists(), "a live run is not touched");
    live_lock.release();
}

#[test]
fn a_symlinked_or_shared_root_is_refused() {
    let me = euid();
    let link = Path::new(SHM_DIR).join(format!("{ROOT_STEM}{me}-link{}", std::process::id()));
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink("/tmp", &link).expect("symlink");
    assert!(matches!(check_private_dir(&link, me), Err(OwnershipError::Unsafe { .. })));
    std::fs::remove_file(&link).expect("remove link");
    let open = Path::new(SHM_DIR).join(format!("{ROOT_STEM}{me}-open{}", std::process::id()));
    std::fs::DirBuilder::new().mode(0o777).create(&open).expect("dir");
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).expect("chmod");
    assert!(matches!(check_private_dir(&open, me), Err(OwnershipError::Unsafe { .. })));
    std::fs::remove_dir(&open).expect("remove dir");
}

#[test]
fn a_symlinked_lock_is_refused() {
    let p = prefix("e");
    let target = std::env::temp_dir().join(format!("lock-target-{}", std::process::id()));
    touch(&target);
    std::os::unix::fs::symlink(&target, lock_path(&p)).expect("symlink");
    assert!(matches!(RunLock::acquire(&p, None), Err(OwnershipError::Unsafe { .. })));
    assert_eq!(std::fs::read(&target).expect("target"), b"canary", "the symlink's target is untouched");
    std::fs::remove_file(lock_path(&p)).expect("remove link");
    std::fs::remove_file(&target).expect("remove target");
}
