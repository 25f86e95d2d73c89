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
# Bounds of the parameters that size work or memory or overflow the numerics: refused at
# load by their model description's min and max (tests/test_bounds.py).
bound_decoys:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoys=1000000", --out, "{out}"]
  message: "decoys: expected a value in [0, 64] (min and max in the model description), got 1000000"
bound_decoys_negative:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoys=-1", --out, "{out}"]
  message: "decoys: expected a value in [0, 64]"
bound_twins:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.twins=65", --out, "{out}"]
  message: "twins: expected a value in [0, 64]"
bound_clutter:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.clutter=100000", --out, "{out}"]
  message: "clutter: expected a value in [0, 64]"
bound_blur:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.blur=1e6", --out, "{out}"]
  message: "blur: expected a value in [0, 5]"
bound_exposure:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.exposure=10", --out, "{out}"]
  message: "exposure: expected a value in [0, 0.05]"
bound_decoy_ring_max:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoy_ring_max=1e300", --out, "{out}"]
  message: "decoy_ring_max: expected a value in [0, 50]"
bound_decoy_ring_min:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoy_ring_min=1e9", --out, "{out}"]
  message: "decoy_ring_min: expected a value in [0, 50]"
bound_decoy_clearance:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoy_clearance=1e12", --out, "{out}"]
  message: "decoy_clearance: expected a value in [0, 10]"
bound_twin_path_length:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.twin_path_length=1e300", --out, "{out}"]
  message: "twin_path_length: expected a value in [0, 200]"
bound_twin_turn_radius:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.twin_turn_radius=-5", --out, "{out}"]
  message: "twin_turn_radius: expected a value in [0, 200]"
bound_image_noise:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.image_noise=1e300", --out, "{out}"]
  message: "image_noise: expected a value in [0, 32]"
bound_texture_std:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.texture_std=1e3", --out, "{out}"]
  message: "texture_std: expected a value in [0, 64]"
bound_salt_pepper:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.salt_pepper=0.5", --out, "{out}"]
  message: "salt_pepper: expected a value in [0, 0.2]"
bound_light_gradient:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.light_gradient=2", --out, "{out}"]
  message: "light_gradient: expected a value in [0, 0.8]"
bound_shadow_depth:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.shadow_depth=1", --out, "{out}"]
  message: "shadow_depth: expected a value in [0, 0.9]"
bound_min_confidence:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.min_confidence=1.5", --out, "{out}"]
  message: "min_confidence: expected a value in [0, 1]"
bound_render:
  args: [run, "{paper}", --set, "camera.render=2", --out, "{out}"]
  message: "render: expected a value in [0, 1]"
bound_frame_rate:
  args: [run, "{paper}", --set, "camera.frame_rate=1e9", --out, "{out}"]
  message: "frame_rate: expected a value in [-inf, 1000]"
bound_pixel_noise:
  args: [run, "{paper}", --set, "camera.pixel_noise=1e300", --out, "{out}"]
  message: "pixel_noise: expected a value in [-inf, 100000]"
bound_image_width:
  args: [run, "{configs}/paper_rendered.yaml", --set, "parameters.camera_width=100000", --out, "{out}"]
  message: "camera.width, vision.width, guidance.width: expected a value in [1, 4096]"
bound_image_height:
  args: [run, "{configs}/paper_rendered.yaml", --set, "parameters.camera_height=0", --out, "{out}"]
  message: "parameters.camera_height.bind.0: camera.height, vision.height, guidance.height: expected a value in [1, 4096]"
bound_wind_L_v_tiny:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.L_v=1e-300", --out, "{out}"]
  message: "L_v: expected a value in [1, 10000] (min and max in the model description), got 1e-300"
bound_wind_L_u_tiny:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.L_u=5e-324", --out, "{out}"]
  message: "L_u: expected a value in [1, 10000]"
bound_wind_L_w_huge:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.L_w=1e308", --out, "{out}"]
  message: "L_w: expected a value in [1, 10000]"
bound_wind_V_ref_tiny:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.V_ref=1e-300", --out, "{out}"]
  message: "V_ref: expected a value in [0.1, 100]"
bound_wind_sigma_u_huge:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.sigma_u=1e300", --out, "{out}"]
  message: "sigma_u: expected a value in [0, 30]"
bound_wind_sigma_v_negative:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.sigma_v=-1", --out, "{out}"]
  message: "sigma_v: expected a value in [0, 30]"
bound_wind_sigma_w_huge:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.sigma_w=1e20", --out, "{out}"]
  message: "sigma_w: expected a value in [0, 30]"
bound_wind_speed:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.wind_speed=1e10", --out, "{out}"]
  message: "wind_speed: expected a value in [0, 100]"
bound_wind_gust_amplitude:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.gust_amplitude=-1e300", --out, "{out}"]
  message: "gust_amplitude: expected a value in [-100, 100]"
bound_wind_gust_length_tiny:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.gust_length=1e-300", --out, "{out}"]
  message: "gust_length: expected a value in [0.001, inf]"
step_timeout_huge:
  args: [run, "{paper}", --set, "experiment.step_timeout=1e300", --out, "{out}"]
  message: "experiment.step_timeout: expected a number <= 86400, got 1e+300"
# Campaigns that no run could succeed in, refused at load.
campaign_empty:
  files: {empty.yml: ""}
  args: [sweep, "{tmp}/empty.yml", --workers, "0", --out, "{out}"]
  message: "empty.yml: empty: expected a campaign (base, runs, vary, grid, success, ...)"
campaign_min_above_max:
  files:
    c.yml: "base: {paper}\nruns: 2\nsuccess:\n  horizontal_error_rms_settled: {min: 5, max: 1}\n"
  args: [sweep, "{tmp}/c.yml", --workers, "0", --out, "{out}"]
  message: "success.horizontal_error_rms_settled: expected min <= max (no run could succeed), got min 5 > max 1"
campaign_base_without_mission:
  files:
    base.yaml: "experiment: {stop: 0.01}\ncomponents:\n  src: {fmu: \"{fmu:QttIntegrator}\"}\n"
    c.yml: "base: base.yaml\nruns: 2\nvary:\n  src.u: {dist: uniform, low: 0, high: 1}\n"
  args: [sweep, "{tmp}/c.yml", --workers, "0", --out, "{out}"]
  message: "base: expected a config with a mission: section (the campaign's metrics come from it)"
campaign_vary_an_output:
  files:
    c.yml: "base: {paper}\nruns: 2\nvary:\n  uav.x: {dist: uniform, low: 0, high: 1}\n"
  args: [sweep, "{tmp}/c.yml", --workers, "0", --out, "{out}"]
  message: "vary.uav.x: expected a parameter or an input, uav.x is an output"
campaign_draw_low_above_high:
  files:
    c.yml: "base: {paper}\nruns: 2\nvary:\n  uav.m: {dist: uniform, low: 1, high: 0.5}\n"
  args: [sweep, "{tmp}/c.yml", --workers, "0", --out, "{out}"]
  message: "vary.uav.m.low: expected low <= high, got 1 > 0.5"
# Inputs declared open on purpose (components.NAME.open) must be inputs of the component.
open_an_output:
  files: {c.yaml: "extends: {paper}\ncomponents:\n  uav:\n    open: [fdx, x]\n"}
  args: [run, "{tmp}/c.yaml", --out, "{out}"]
  message: "c.yaml: components.uav.open.1: expected an input (left open on purpose), uav.x is an output"
open_unknown_input:
  files: {c.yaml: "extends: {paper}\ncomponents:\n  uav:\n    open: [fdxx]\n"}
  args: [run, "{tmp}/c.yaml", --out, "{out}"]
  message: "components.uav.open.0: component uav has no variable 'fdxx' (did you mean fdx?)"
open_not_a_list:
  files: {c.yaml: "extends: {paper}\ncomponents:\n  camera:\n    open: alt_prior\n"}
  args: [run, "{tmp}/c.yaml", --out, "{out}"]
  message: "components.camera.open: expected a list of input names, got 'alt_prior'"
# The other side of each bound, and the bounds added since (same check, same line).
bound_camera_calibrated_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.calibrated=-1", --out, "{out}"]
  message: "calibrated: expected a value in [0, 1] (min and max in the model description)"
bound_camera_calibrated_above:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.calibrated=2", --out, "{out}"]
  message: "calibrated: expected a value in [0, 1] (min and max in the model description)"
bound_camera_render_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.render=-1", --out, "{out}"]
  message: "render: expected a value in [0, 1] (min and max in the model description)"
bound_camera_texture_std_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.texture_std=-1.0", --out, "{out}"]
  message: "texture_std: expected a value in [0, 64] (min and max in the model description)"
bound_camera_image_noise_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.image_noise=-1.0", --out, "{out}"]
  message: "image_noise: expected a value in [0, 32] (min and max in the model description)"
bound_camera_salt_pepper_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.salt_pepper=-1.0", --out, "{out}"]
  message: "salt_pepper: expected a value in [0, 0.2] (min and max in the model description)"
bound_camera_blur_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.blur=-1.0", --out, "{out}"]
  message: "blur: expected a value in [0, 5] (min and max in the model description)"
bound_camera_exposure_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.exposure=-1.0", --out, "{out}"]
  message: "exposure: expected a value in [0, 0.05] (min and max in the model description)"
bound_camera_light_gradient_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.light_gradient=-1.0", --out, "{out}"]
  message: "light_gradient: expected a value in [0, 0.8] (min and max in the model description)"
bound_camera_shadow_depth_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.shadow_depth=-1.0", --out, "{out}"]
  message: "shadow_depth: expected a value in [0, 0.9] (min and max in the model description)"
bound_camera_target_code_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.target_code=-2", --out, "{out}"]
  message: "target_code: expected a value in [-1, 7] (min and max in the model description)"
bound_camera_target_code_above:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.target_code=8", --out, "{out}"]
  message: "target_code: expected a value in [-1, 7] (min and max in the model description)"
bound_camera_decoy_ring_min_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoy_ring_min=-1.0", --out, "{out}"]
  message: "decoy_ring_min: expected a value in [0, 50] (min and max in the model description)"
bound_camera_decoy_ring_max_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoy_ring_max=-1.0", --out, "{out}"]
  message: "decoy_ring_max: expected a value in [0, 50] (min and max in the model description)"
bound_camera_decoy_clearance_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.decoy_clearance=-1.0", --out, "{out}"]
  message: "decoy_clearance: expected a value in [0, 10] (min and max in the model description)"
bound_camera_twins_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.twins=-1", --out, "{out}"]
  message: "twins: expected a value in [0, 64] (min and max in the model description)"
bound_camera_twin_turn_radius_above:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.twin_turn_radius=2001.0", --out, "{out}"]
  message: "twin_turn_radius: expected a value in [0, 200] (min and max in the model description)"
bound_camera_twin_path_length_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.twin_path_length=-1.0", --out, "{out}"]
  message: "twin_path_length: expected a value in [0, 200] (min and max in the model description)"
bound_camera_clutter_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.clutter=-1", --out, "{out}"]
  message: "clutter: expected a value in [0, 64] (min and max in the model description)"
bound_camera_min_confidence_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.min_confidence=-1.0", --out, "{out}"]
  message: "min_confidence: expected a value in [0, 1] (min and max in the model description)"
bound_camera_prior_source_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.prior_source=-1", --out, "{out}"]
  message: "prior_source: expected a value in [0, 1] (min and max in the model description)"
bound_camera_prior_source_above:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.prior_source=2", --out, "{out}"]
  message: "prior_source: expected a value in [0, 1] (min and max in the model description)"
bound_camera_size_tolerance_below:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.size_tolerance=-1.0", --out, "{out}"]
  message: "size_tolerance: expected a value in [0, 1] (min and max in the model description)"
bound_camera_size_tolerance_above:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.size_tolerance=11.0", --out, "{out}"]
  message: "size_tolerance: expected a value in [0, 1] (min and max in the model description)"
bound_wind_wind_speed_below:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.wind_speed=-1.0", --out, "{out}"]
  message: "wind_speed: expected a value in [0, 100] (min and max in the model description)"
bound_wind_sigma_u_below:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.sigma_u=-1.0", --out, "{out}"]
  message: "sigma_u: expected a value in [0, 30] (min and max in the model description)"
bound_wind_sigma_v_above:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.sigma_v=301.0", --out, "{out}"]
  message: "sigma_v: expected a value in [0, 30] (min and max in the model description)"
bound_wind_sigma_w_below:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.sigma_w=-1.0", --out, "{out}"]
  message: "sigma_w: expected a value in [0, 30] (min and max in the model description)"
bound_wind_L_u_above:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.L_u=100001.0", --out, "{out}"]
  message: "L_u: expected a value in [1, 10000] (min and max in the model description)"
bound_wind_L_v_above:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.L_v=100001.0", --out, "{out}"]
  message: "L_v: expected a value in [1, 10000] (min and max in the model description)"
bound_wind_L_w_below:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.L_w=0.0", --out, "{out}"]
  message: "L_w: expected a value in [1, 10000] (min and max in the model description)"
bound_wind_V_ref_above:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.V_ref=1001.0", --out, "{out}"]
  message: "V_ref: expected a value in [0.1, 100] (min and max in the model description)"
bound_wind_gust_amplitude_above:
  args: [run, "{configs}/paper_wind.yaml", --set, "wind.gust_amplitude=1001.0", --out, "{out}"]
  message: "gust_amplitude: expected a value in [-100, 100] (min and max in the model description)"
# The bounds through every way a value is given: a config file, a part, a campaign's set,
# export-ssp.
bound_in_a_config_file:
  files: {c.yaml: "extends: {configs}/paper_wind.yaml\ncomponents:\n  wind:\n    parameters: {L_v: 0.5}\n"}
  args: [run, "{tmp}/c.yaml", --out, "{out}"]
  message: "c.yaml: components.wind.parameters.L_v: expected a value in [1, 10000] (min and max in the model description), got 0.5"
bound_in_a_part:
  files:
    part.yaml: "components:\n  camera:\n    parameters: {decoys: 100}\n"
    c.yaml: "extends: [{configs}/paper_rendered.yaml, part.yaml]\n"
  args: [run, "{tmp}/c.yaml", --out, "{out}"]
  message: "part.yaml: components.camera.parameters.decoys: expected a value in [0, 64]"
bound_in_a_campaign_set:
  files:
    c.yml: "base: {configs}/paper_wind.yaml\nruns: 2\nset:\n  wind.sigma_w: 1000.0\n"
  args: [sweep, "{tmp}/c.yml", --workers, "0", --out, "{out}"]
  message: "c.yml: set: --set: components.wind.set.sigma_w: expected a value in [0, 30]"
bound_in_export_ssp:
  args: [export-ssp, "{configs}/paper_wind.yaml", --set, "wind.V_ref=0", -o, "{out}/wind.ssp"]
  message: "V_ref: expected a value in [0.1, 100] (min and max in the model description), got 0"
bound_target_code:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.target_code=8", --out, "{out}"]
  message: "target_code: expected a value in [-1, 7]"
bound_prior_source:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.prior_source=2", --out, "{out}"]
  message: "prior_source: expected a value in [0, 1]"
bound_size_tolerance:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.size_tolerance=1e300", --out, "{out}"]
  message: "size_tolerance: expected a value in [0, 1]"
bound_calibrated:
  args: [run, "{configs}/paper_rendered.yaml", --set, "camera.calibrated=-1", --out, "{out}"]
  message: "calibrated: expected a value in [0, 1]"
step_timeout_above_a_day:
  args: [run, "{paper}", --set, "experiment.step_timeout=86401", --out, "{out}"]
  message: "experiment.step_timeout: expected a number <= 86400, got 86401"
