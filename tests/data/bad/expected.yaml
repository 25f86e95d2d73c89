# The bad-input corpus: file -> a fragment of its one-line message (exit status 2).
# .yaml: quadtrack run FILE; .fmu: quadtrack info FILE; .ssp: quadtrack run FILE.
# The archives are written by make_corpus.py.
connection_factor_on_integer.yaml: factor/offset need Real variables
connection_no_arrow.yaml: expected 'a.out -> b.in'
connection_to_output.yaml: expected an input as the target
connection_twice.yaml: input camera.xt is already connected (connections.0)
connection_type_mismatch.yaml: 'type mismatch: camera.frame is Integer'
connection_unknown_component.yaml: unknown component 'targt' (did you mean target?)
connection_unknown_variable.yaml: component target has no variable 'xtt'
connections_not_list.yaml: 'connections: expected a list'
dotted_component_name.yaml: expected a component name without '.'
event_off_grid.yaml: expected a time on the step grid within the experiment
event_sets_output.yaml: expected an input or a tunable parameter
event_until_before_at.yaml: expected a time on the step grid after at
event_without_set.yaml: 'events.0.set: expected a mapping comp.var: value'
experiment_not_mapping.yaml: 'experiment: expected a mapping, got int'
extends_itself.yaml: extends itself
extends_missing.yaml: 'no_such_base.yaml: cannot read'
fmu_bad_xml.fmu: invalid modelDescription.xml
fmu_duplicate_name.fmu: The variable name "y" (line 7) is not unique
fmu_duplicate_vr.fmu: value reference 0 (Real) is shared by u (input) and y2 (output)
fmu_empty.fmu: not a zip archive
fmu_fmi1.fmu: FMI version 1.0, expected 2.0 or 3.0
fmu_fmi3.fmu: "attribute 'guid' is not allowed"
fmu_missing_vr.fmu: '''valueReference'' is required but missing'
fmu_model_exchange_only.fmu: not a co-simulation FMU
fmu_no_binary.fmu: no binary for this platform
fmu_no_model_description.fmu: no modelDescription.xml in the archive
fmu_not_string.yaml: expected a model name or a path
fmu_not_zip.fmu: not a zip archive
fmu_truncated.fmu: not a zip archive
fmu_unsafe_absolute.fmu: (absolute path)
fmu_unsafe_dotdot.fmu: unsafe archive entry '../../escaped.txt' (leaves the folder)
fmu_unsafe_symlink.fmu: unsafe archive entry 'resources/passwd' (symbolic link)
missing_fmu_file.yaml: no such FMU file
missing_stop.yaml: 'experiment.stop: expected a number (required)'
multiple_zero.yaml: 'multiple: expected a positive integer, got 0'
negative_step.yaml: 'experiment.step: expected a number > 0'
no_components.yaml: 'components: expected a mapping of component names'
output_as_parameter.yaml: expected a parameter; target.xt is
parameter_under_start.yaml: expected an input (set parameters under parameters:)
parameters_not_mapping.yaml: expected a mapping of variable names to values
record_interval_off_grid.yaml: 'record.interval: expected a whole multiple of the step'
record_matches_nothing.yaml: pattern 'target.nothing*' matches no variable
seed_not_integer.yaml: 'experiment.seed: expected an integer, got 1.5'
ssp_bad_xml.ssp: SystemStructure.ssd
ssp_dangling_connector.ssp: ghost
ssp_dangling_element.ssp: ghost
ssp_no_ssd.ssp: SystemStructure.ssd
ssp_not_zip.ssp: zip
ssp_truncated.ssp: zip
ssp_unsafe_dotdot.ssp: unsafe archive entry '../x.fmu'
ssp_unsafe_symlink.ssp: (symbolic link)
step_timeout_negative.yaml: 'experiment.step_timeout: expected a number > 0'
stop_before_start.yaml: expected stop > start
stop_infinite.yaml: expected a finite number
stop_not_number.yaml: 'experiment.stop: expected a number, got ''soon'''
stop_off_grid.yaml: expected start + a whole number of steps
truncated_fmu_in_config.yaml: not a zip archive
unknown_algorithm.yaml: (did you mean gauss-seidel?)
unknown_component_key.yaml: unknown key (did you mean parameters?)
unknown_model.yaml: unknown model 'GroundTarget2'
unknown_parameter.yaml: has no variable 'sped' (did you mean speed?)
unknown_top_key.yaml: 'recrod: unknown key (did you mean record?)'
wrong_value_type.yaml: expected a Real (number), got 'fast'
yaml_alias_bomb.yaml: too large
yaml_binary.yaml: not UTF-8 text
yaml_recursive.yaml: recursive
yaml_syntax.yaml: YAML syntax error
yaml_top_list.yaml: expected a mapping at the top level
algorithm_not_text.yaml: 'experiment.algorithm: expected one of gauss-seidel, jacobi, got 3'
boolean_not_bool.yaml: expected a Boolean (true/false), got 2
component_comma.yaml: 'components.a,b: expected a component name of letters'
component_digit_first.yaml: starting with a letter or '_'
component_newline.yaml: 'components.a\nb: expected a component name'
component_not_mapping.yaml: 'components.target: expected a mapping with fmu: ..., got int'
component_quote.yaml: expected a component name of letters
component_space.yaml: 'components.my target: expected a component name'
components_list.yaml: 'components: expected a mapping of component names'
connection_factor_string.yaml: 'factor: expected a number, got ''big'''
connection_not_text.yaml: expected 'a.out -> b.in' or a mapping, got 42
connection_to_parameter.yaml: 'camera.f is a parameter: expected an input as the target'
connection_unknown_key.yaml: 'connections.0.gain: unknown key'
connections_add_twice.yaml: input camera.x is already connected
connections_edit_unknown_key.yaml: 'connections.replace: unknown key'
connections_remove_nothing.yaml: 'connections.remove: ''camera.nothing'' matches no connection'
duplicate_component.yaml: duplicate key 'target'
duplicate_parameter.yaml: duplicate key 'speed'
duplicate_top_key.yaml: duplicate key 'experiment' (first at line 1)
event_at_stop.yaml: expected a time before the stop time
event_unknown_key.yaml: 'events.0.when: unknown key'
event_until_off_grid.yaml: expected a time on the step grid after at
event_value_wrong_type.yaml: expected a Real (number), got 'high'
events_not_list.yaml: 'events: expected a list'
extends_folder.yaml: a folder, expected a YAML config
fmu_bad_compression.fmu: uses an unsupported compression (method 97)
fmu_encrypted.fmu: archive entry 'modelDescription.xml' is encrypted
fmu_is_folder.yaml: a folder, expected an archive file
include_not_text.yaml: 'include: expected a file name or a list of file names'
init_iterations_zero.yaml: 'experiment.init_iterations: expected a positive integer, got 0'
init_tolerance_negative.yaml: 'experiment.init_tolerance: expected a number >= 0'
integer_given_real.yaml: expected an Integer, got 1.5
integer_too_big.yaml: (32 bits), got 4294967298
integer_too_small.yaml: (32 bits), got -2147483649
mission_figures_not_bool.yaml: 'mission.figures: expected true or false'
mission_role_missing_variables.yaml: component camera cannot be the mission's target
mission_unknown_component.yaml: 'mission.roles.target: expected a component name, got ''nobody'''
mission_unknown_key.yaml: 'mission.lock: unknown key'
mission_unknown_role.yaml: unknown role 'pilot'
multiple_too_big.yaml: 'expected at most the run''s 1000 steps, got 5000: the component would never step'
real_inf.yaml: expected a finite Real, got -inf
real_nan.yaml: expected a finite Real, got nan
record_interval_negative.yaml: 'record.interval: expected a number > 0'
record_pattern_not_string.yaml: expected a glob pattern such as plant.*, got 3
record_unknown_key.yaml: 'record.every: unknown key'
seed_out_of_range.yaml: 'experiment.seed: expected an integer in'
seed_too_big.yaml: 'experiment.seed: expected at most 2147483646'
ssp_component_not_fmu.ssp: expected application/x-fmu-sharedlibrary (an FMU)
ssp_hint_huge.ssp: 'value 1e+300: expected a step of at least the base step'
ssp_hint_tiny.ssp: expected a step of at least the base step
ssp_nested_system.ssp: nested systems are not supported
ssp_parameter_mapping.ssp: ssd:ParameterMapping is not supported
ssp_system_connector.ssp: system connectors are not supported
ssp_upper_case.SSP: not a zip archive
start_huge.yaml: cannot resolve the step
start_not_number.yaml: 'experiment.start: expected a number, got ''now'''
step_denormal.yaml: expected at most 1e+12 steps
step_timeout_zero.yaml: 'experiment.step_timeout: expected a number > 0'
unit_mismatch.yaml: 'unit mismatch: uav.vx is in m/s, camera.x in m'
yaml12_underscore.yaml: YAML reads 1_000 as text
yaml12_inf_word.yaml: "experiment.stop: expected a number, got 'inf' (YAML reads inf as text"
yaml_empty.yaml: 'empty: expected a YAML config'
yaml_tab.yaml: YAML syntax error
