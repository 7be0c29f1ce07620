//! Dev tool: live heap after each construction step and the peak of each phase.
use decomposition::Environment;
use depsim::app::commands::{coupled_model, slab_grid};
use depsim::dynamics::stepper::RateModel;
use depsim::scene::{Limits, Scene};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if l.size() >= 16 << 20 && std::env::var_os("HEAP_BT").is_some() {
            eprintln!(
                "alloc {} bytes\n{}",
                l.size(),
                std::backtrace::Backtrace::force_capture()
            );
        }
        let p = System.alloc(l);
        let n = LIVE.fetch_add(l.size(), Relaxed) + l.size();
        PEAK.fetch_max(n, Relaxed);
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        if l.size() >= 16 << 20 && std::env::var_os("HEAP_BT").is_some() {
            eprintln!("zeroed {} bytes", l.size());
        }
        let p = System.alloc_zeroed(l);
        let n = LIVE.fetch_add(l.size(), Relaxed) + l.size();
        PEAK.fetch_max(n, Relaxed);
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l);
        LIVE.fetch_sub(l.size(), Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let q = System.realloc(p, l, n);
        if n > l.size() {
            let v = LIVE.fetch_add(n - l.size(), Relaxed) + n - l.size();
            PEAK.fetch_max(v, Relaxed);
        } else {
            LIVE.fetch_sub(l.size() - n, Relaxed);
        }
        q
    }
}
#[global_allocator]
static A: Counting = Counting;

fn mib(b: usize) -> f64 {
    b as f64 / 1048576.0
}
fn status(key: &str) -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let l = s.lines().find(|l| l.starts_with(key)).unwrap();
    l.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() / 1024.0
}
fn mark(rank: usize, what: &str) {
    if rank == 0 {
        eprintln!(
            "{what:22} heap live {:8.2} peak {:8.2} | rss {:8.2} hwm {:8.2} MiB",
            mib(LIVE.load(Relaxed)),
            mib(PEAK.load(Relaxed)),
            status("VmRSS:"),
            status("VmHWM:")
        );
    }
    PEAK.store(LIVE.load(Relaxed), Relaxed);
    std::fs::write("/proc/self/clear_refs", "5").unwrap();
}

fn main() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let r = comm.rank();
    let path = std::env::args().nth(1).unwrap();
    let scene = Scene::load(path.as_ref(), &Limits::ranks(comm.size())).unwrap();
    mark(r, "scene");
    let slab = slab_grid(&scene, comm).unwrap();
    let electric = depsim::dynamics::electric_forces::ElectricForces::new(
        comm,
        &slab,
        scene.electric,
        scene.fluid,
        depsim::app::commands::electric_options(&scene),
    )
    .unwrap();
    mark(r, "electric new");
    drop(electric);
    mark(r, "electric dropped");
    let mut model = coupled_model(&scene, comm, &slab).unwrap();
    mark(r, "model new");
    let states = model.states();
    let _ = model.forces.solve(&model.particles.clone()).unwrap();
    mark(r, "electric solve");
    let _ = model.forces.solve(&model.particles.clone()).unwrap();
    mark(r, "electric solve warm");
    let ev = model.evaluate(0.0, &states).unwrap();
    mark(r, "evaluation");
    let _ = model.evaluate(0.0, &states).unwrap();
    mark(r, "evaluation 2");
    drop(ev);
}
