# Provenance of every value of reference.yaml (keys and units: book/specification.md).
# Each group of keys: status (sourced | assumed | sourced total, split assumed | ...) and rationale.
# A key is matched by its longest listed prefix.
groups:
  name: {status: sourced, rationale: "Hitachi/ALWEG-type two-axle bogie, as in the 15-DOF straddle-monorail literature"}
  gravity: {status: standard, rationale: "standard gravity, rounded"}
  car_body.mass: {status: "sourced total, split assumed", rationale: "about 15 t per empty car (Scomi SUTRA); 10.5 t body + 2 x 2.25 t bogies, the bogie share of a light straddle car"}
  car_body: {status: assumed, rationale: "inertias of a uniform box 11.2 x 3.08 x 3.2 m; CG height from the proportions of a 0.8 x 1.4 m beam and a 0.94 m tyre"}
  bogie.mass: {status: "sourced total, split assumed", rationale: "15 t car total; bogie share of a light straddle car"}
  bogie: {status: assumed, rationale: "inertias of a uniform box 2.4 x 1.3 x 1.5 m; a and the CG height from the proportions of the beam and tyres"}
  geometry: {status: assumed, rationale: "proportions of a 0.8 x 1.4 m beam and a 0.94 m running tyre"}
  suspension.running_tyre.vertical_stiffness: {status: assumed, rationale: "truck tyre of 57 kN rated load (the thesis' 12,800 lb)"}
  suspension.running_tyre: {status: assumed, rationale: "light tyre damping, a common value for a truck tyre"}
  geometry.guide_wheel_contact_half_width: {status: "sourced beam width", rationale: "the wheels roll on the faces of the 0.8 m beam: half its width"}
  geometry.stabilizing_wheel_contact_half_width: {status: "sourced beam width", rationale: "the wheels roll on the faces of the 0.8 m beam: half its width"}
  suspension.guide_wheel: {status: assumed, rationale: "smaller preloaded tyre"}
  suspension.stabilizing_wheel: {status: assumed, rationale: "smaller preloaded tyre"}
  suspension.guide_wheel.preload: {status: assumed, rationale: "guide and stabilizing wheels are pressed against the beam so that they keep contact (Zhang, Ji and Ren, Proc. IMechE F 233(2), 2019, whose values were not read); 8 kN per wheel, of the order of the 4-6 kN that a 10 kN lateral force moves between the wheels of the thesis model"}
  suspension.stabilizing_wheel.preload: {status: assumed, rationale: "as the guide-wheel preload"}
  suspension.running_tyre.cornering_coefficient: {status: assumed, rationale: "side slip proportional to the static normal load (the running tyres' load changes from about 18 to 33 kN between AW0 and AW3); 9.4 per rad = 0.16 per degree, inside the 0.1-0.2 per degree commonly quoted for truck tyres at part load (no tyre data sheet could be read), giving about 250 kN/rad per tyre at AW2, the order of the Chongqing 15-DOF models (whose tables were not read)"}
  suspension.guide_wheel.cornering_stiffness: {status: assumed, rationale: "constant: the wheel's normal load is its mounting preload, the same in every load case; 75 kN/rad = 9.4 per rad x the 8 kN preload, the running tyres' coefficient on the smaller tyre"}
  suspension.stabilizing_wheel.cornering_stiffness: {status: assumed, rationale: "as the guide wheel"}
  suspension.anti_roll_bar: {status: assumed, rationale: "none: the reference car's roll is held by the air springs' spread alone; the roll-stability margin of the book tells whether a bar is needed"}
  suspension.air_spring: {status: assumed, rationale: "car-body bounce about 1.5 Hz empty, 1.0 Hz crush-loaded"}
  suspension.air_spring.vertical_damping: {status: assumed, rationale: "car-body bounce damping about 12-17 %"}
  suspension.air_spring.lateral_damping: {status: assumed, rationale: "car-body bounce damping about 12-17 %, lateral alike"}
  outline.body_length: {status: sourced, rationale: "SUTRA end car, 11.2 m"}
  outline.body_width: {status: sourced, rationale: "SUTRA car, 3.08 m wide"}
  outline.body_height: {status: assumed, rationale: "the box used for the inertia estimate"}
  outline.floor_height: {status: assumed, rationale: "floor over the bogies of a straddle car"}
  outline.running_tyre_diameter: {status: sourced, rationale: "SUTRA running tyre, 0.94 m"}
  outline.guide_wheel_diameter: {status: sourced, rationale: "the thesis' 21.5 in guide tyres"}
  outline.beam_width: {status: sourced, rationale: "SUTRA beam, 0.8 m wide"}
  outline.beam_height: {status: assumed, rationale: "a common straddle-beam depth"}
  payload.passenger_mass: {status: assumed, rationale: "75 kg per passenger, a common design value"}
  payload: {status: assumed, rationale: "passengers as a uniform thin slab over the floor"}
  load_cases: {status: "capacity sourced", rationale: "20 seated + 139 standing passengers (SUTRA); AW1 seated, AW2 normal, AW3 crush"}
