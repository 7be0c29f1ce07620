//! Bad output requests give errors that name the problem, and leave no file behind.
//! One test function: MPI is initialised once per process (a singleton run, no mpirun).

use decomposition::{Environment, Field, Stagger};
use depsim::grid::{Grid, SlabGrid};
use depsim::io::{
    plot_cell_field, plot_field, write_snapshot, FieldData, FieldPlot, MarkerData, MarkerQuantity,
    OutputError, OutputSeries, RunInfo, Snapshot,
};

fn snapshot<'a>(fields: &'a [FieldData<'a>], time: f64) -> Snapshot<'a> {
    Snapshot {
        time,
        step: 0,
        fields,
        particles: &[],
        markers: None,
    }
}

#[test]
fn bad_requests_fail_clearly_and_atomically() {
    let env = Environment::init().unwrap();
    let comm = env.comm();
    let base = std::env::temp_dir().join(format!("depsim_output_errors_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    let grid = Grid::new(100e-6, 50e-6, 20, 10);
    let slabs = SlabGrid::new(grid.clone(), comm, 2).unwrap();
    let cell = Field::from_fn(slabs.layout(Stagger::Cell, 1, false).unwrap(), |i, j| {
        (i * 100 + j) as f64
    });
    let run = RunInfo::new("scene");
    let msg = |e: OutputError| e.to_string();

    // A field laid out for another grid.
    let other = SlabGrid::new(Grid::new(100e-6, 50e-6, 40, 20), comm, 2).unwrap();
    let wrong = Field::zeros(other.layout(Stagger::Cell, 1, false).unwrap());
    let fields = [FieldData::new("phi", "V", &wrong)];
    let path = base.join("wrong.h5");
    let e = msg(write_snapshot(comm, &path, &grid, &run, &snapshot(&fields, 0.0)).unwrap_err());
    assert!(e.contains("field phi") && e.contains("40 x 20"), "{e}");
    assert!(!path.exists());

    // Two fields of one name; a name that is not a plain identifier.
    let fields = [
        FieldData::new("phi", "V", &cell),
        FieldData::new("phi", "V", &cell),
    ];
    let e = msg(write_snapshot(comm, &path, &grid, &run, &snapshot(&fields, 0.0)).unwrap_err());
    assert!(e.contains("phi given twice"), "{e}");
    let fields = [FieldData::new("a/b", "V", &cell)];
    let e = msg(write_snapshot(comm, &path, &grid, &run, &snapshot(&fields, 0.0)).unwrap_err());
    assert!(e.contains("\"a/b\""), "{e}");

    // Markers with too few position values.
    let fields = [FieldData::new("phi", "V", &cell)];
    let markers = MarkerData {
        ids: &[0, 1],
        positions: &[1e-6, 1e-6],
        quantities: vec![],
    };
    let mut snap = snapshot(&fields, 0.0);
    snap.markers = Some(&markers);
    let e = msg(write_snapshot(comm, &path, &grid, &run, &snap).unwrap_err());
    assert!(e.contains("2 markers need 4 position values"), "{e}");

    // A marker quantity whose name would not survive as a dataset or XML attribute name.
    let markers = MarkerData {
        ids: &[0],
        positions: &[1e-6, 1e-6],
        quantities: vec![MarkerQuantity {
            name: "t<x>",
            unit: "Pa",
            components: 1,
            values: &[0.0],
        }],
    };
    snap.markers = Some(&markers);
    let e = msg(write_snapshot(comm, &path, &grid, &run, &snap).unwrap_err());
    assert!(e.contains("marker quantity name \"t<x>\""), "{e}");

    // A directory that cannot be created (a file is in the way).
    let blocker = base.join("blocker");
    std::fs::write(&blocker, b"x").unwrap();
    let e = msg(OutputSeries::new(comm, &blocker.join("out"), &grid, run.clone()).unwrap_err());
    assert!(
        e.contains("create directory") && e.contains("blocker"),
        "{e}"
    );

    // A file that cannot be created: HDF5's error, naming the file.
    let e = msg(write_snapshot(
        comm,
        &blocker.join("x.h5"),
        &grid,
        &run,
        &snapshot(&fields, 0.0),
    )
    .unwrap_err());
    assert!(e.contains("creating") && e.contains("x.h5.tmp"), "{e}");

    // A misspelt transfer mode.
    std::env::set_var("DEPSIM_HDF5_TRANSFER", "colective");
    let e = msg(write_snapshot(comm, &path, &grid, &run, &snapshot(&fields, 0.0)).unwrap_err());
    std::env::remove_var("DEPSIM_HDF5_TRANSFER");
    assert!(
        e.contains("DEPSIM_HDF5_TRANSFER") && e.contains("colective"),
        "{e}"
    );
    assert!(!path.exists());

    // Output times must increase.
    let mut series = OutputSeries::new(comm, &base.join("series"), &grid, run.clone()).unwrap();
    series.write_step(comm, &snapshot(&fields, 1.0)).unwrap();
    let e = msg(series
        .write_step(comm, &snapshot(&fields, 1.0))
        .unwrap_err());
    assert!(e.contains("does not follow"), "{e}");
    assert_eq!(series.entries().len(), 1);
    let names: Vec<String> = std::fs::read_dir(base.join("series"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut names = names;
    names.sort();
    assert_eq!(names, ["fields.xmf", "fields_000000.h5"]);

    // Pictures: values that do not fill the grid.
    let plot = FieldPlot::cells(&[1.0, 2.0, 3.0], 2, 2, 1e-4, 1e-4);
    let e = msg(plot_field(&base.join("bad.png"), &plot).unwrap_err());
    assert!(e.contains("3 values do not fill 2 x 2 cells"), "{e}");
    // A distributed picture whose contour field is laid out for another grid.
    let path = base.join("bad_contour.png");
    let style = FieldPlot::default();
    let e = msg(plot_cell_field(comm, &path, &grid, &cell, Some(&wrong), &[], &style).unwrap_err());
    assert!(
        e.contains("the contour field is Cell, 40 x 20") && e.contains("20 x 10 fields"),
        "{e}"
    );
    assert!(!path.exists());

    let _ = std::fs::remove_dir_all(&base);
}
