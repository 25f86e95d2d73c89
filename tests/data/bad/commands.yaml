# Command-line cases of the bad-input corpus: each runs `quadtrack ARGS` (placeholders: {bad}
# this folder, {paper} configs/paper.yaml, {out} a fresh folder) and must end with STATUS and
# the one line holding MESSAGE. The file cases are in expected.yaml.
set_integer_overflow:
  args: [run, "{paper}", --set, target.motion=4294967298, --out, "{out}"]
  message: "components.target.set.motion: expected an Integer in [-2147483648, 2147483647] (32 bits), got 4294967298"
set_seed_overflow:
  args: [run, "{paper}", --set, experiment.seed=4294967298, --out, "{out}"]
  message: "experiment.seed: expected an integer in"
set_through_a_number:
  args: [run, "{paper}", --set, experiment.stop.x=1, --out, "{out}"]
  message: "--set experiment.stop.x: experiment.stop is a float, not a mapping"
set_into_a_list:
  args: [run, "{paper}", --set, "connections.0=uav.x -> camera.y", --out, "{out}"]
  message: "--set connections.0: connections is a list, not a mapping"
set_unknown_component:
  args: [run, "{paper}", --set, drone.m=1.0, --out, "{out}"]
  message: "--set: drone.m: unknown component 'drone'"
set_without_value:
  args: [run, "{paper}", --set, uav.m, --out, "{out}"]
  message: "--set uav.m: expected comp.var=value"
set_empty_part:
  args: [run, "{paper}", --set, experiment..stop=1, --out, "{out}"]
  message: "expected a dotted path without empty parts"
set_recursive_value:
  args: [run, "{paper}", --set, "uav.m=&a [*a]", --out, "{out}"]
  message: "recursive YAML alias"
set_yaml12_number:
  args: [run, "{paper}", --set, uav.m=nan, --out, "{out}"]
  message: "components.uav.set.m: expected a Real (number), got 'nan' (YAML reads nan as text"
set_unknown_variable:
  args: [run, "{paper}", --set, uav.mm=1.0, --out, "{out}"]
  message: "component uav has no variable 'mm' (did you mean m?)"
set_output:
  args: [run, "{paper}", --set, uav.x=1.0, --out, "{out}"]
  message: "expected a parameter or an input; uav.x is"
set_stop_negative:
  args: [run, "{paper}", --stop, "-1", --out, "{out}"]
  message: "experiment.stop: expected stop > start"
run_a_device:
  args: [run, /dev/zero, --out, "{out}"]
  message: "/dev/zero: not a regular file (a device or a pipe)"
run_a_folder:
  args: [run, "{bad}", --out, "{out}"]
  message: "a folder, expected a YAML config"
run_missing_file:
  args: [run, "{bad}/no_such_config.yaml", --out, "{out}"]
  message: "no_such_config.yaml: cannot read: No such file or directory"
run_unknown_option:
  args: [run, "{paper}", --stpo, "1"]
  message: "unrecognized arguments: --stpo 1"
info_typo:
  args: [info, Quadrotr]
  message: "(did you mean Quadrotor?)"
info_folder:
  args: [info, "{bad}"]
  message: "a folder, expected an archive file"
info_missing:
  args: [info, "{bad}/no_such.fmu"]
  message: "no such FMU file and not one of the project's models"
animate_fps_zero:
  args: [animate, "{bad}", --fps, "0"]
  message: "argument --fps: expected an integer >= 1, got 0"
animate_speed_negative:
  args: [animate, "{bad}", --speed, "-1"]
  message: "argument --speed: expected a finite number > 0, got -1"
animate_not_a_run:
  args: [animate, "{bad}"]
  message: "no result.csv (expected a folder written by quadtrack run)"
plot_not_a_run:
  args: [plot, "{bad}"]
  message: "no result.csv (expected a folder written by quadtrack run)"
compare_not_a_run:
  args: [compare, "{bad}", "{bad}"]
  message: "no result.csv (expected a folder written by quadtrack run)"
sweep_workers_negative:
  args: [sweep, "{bad}/campaign_unknown_metric.yml", --workers, "-1"]
  message: "argument --workers: expected an integer >= 0, got -1"
sweep_runs_negative:
  args: [sweep, "{bad}/campaign_unknown_metric.yml", --runs, "-3"]
  message: "argument --runs: expected an integer >= 1, got -3"
sweep_unknown_metric:
  args: [sweep, "{bad}/campaign_unknown_metric.yml", --workers, "0", --out, "{out}"]
  message: "success.horizontal_error_rms_setled: unknown metric (did you mean horizontal_error_rms_settled?)"
sweep_bound_not_finite:
  args: [sweep, "{bad}/campaign_bound_nan.yml", --workers, "0", --out, "{out}"]
  message: "success.horizontal_error_rms_settled.max: expected a finite number, got nan"
export_ssp_wrong_suffix:
  args: [export-ssp, "{paper}", -o, "{out}/paper.zip"]
  message: "paper.zip: expected a file name ending in .ssp"
unknown_command:
  args: [simulate, "{paper}"]
  message: "invalid choice: 'simulate'"
run_out_is_a_file:
  args: [run, "{paper}", --stop, "0.01", --quiet, --out, "{bad}/expected.yaml"]
  message: "expected.yaml: cannot create the output folder: File exists"
info_of_an_ssp:
  args: [info, "{bad}/ssp_nested_system.ssp"]
  message: "an SSP (a system of FMUs), expected an FMU"
run_an_fmu:
  args: [run, "{bad}/fmu_encrypted.fmu", --out, "{out}"]
  message: "an FMU, expected a config (YAML) or an SSP"
set_negative_settle:
  args: [run, "{paper}", --set, mission.settle=-5, --out, "{out}"]
  message: "mission.settle: expected a number >= 0 [s], got -5.0"
