# A second vehicle for reports and tests: the reference car 3 t heavier (a longer, larger
# design), on stiffer and more strongly damped air springs. Not a sourced vehicle.
# Keys, units and meaning: book/specification.md.
name: Heavier car with stiffer air springs (study vehicle)
gravity: 9.81                 # m/s^2
car_body:                     # empty car body, without bogies
  mass: 13500.0               # kg
  roll_inertia: 17260.0       # kg m^2, about the body's own CG
  pitch_inertia: 118720.0
  yaw_inertia: 118060.0
  cg_height: 1.90             # m above the running surface
bogie:                        # each of the two identical bogies
  mass: 2250.0
  roll_inertia: 739.0
  pitch_inertia: 1502.0
  yaw_inertia: 1397.0
  cg_height: 0.25             # m above the running surface
  half_spacing: 3.5           # a: car centre to bogie centre, m
geometry:
  axle_half_wheelbase: 0.75   # b
  running_tyre_half_track: 0.20   # d_r
  guide_wheel_half_base: 0.75     # b_g
  guide_wheel_height: -0.35       # z_g (below the running surface)
  guide_wheel_contact_half_width: 0.40        # y_g: the beam face (half the 0.8 m beam)
  stabilizing_wheel_height: -1.00 # z_sw
  stabilizing_wheel_contact_half_width: 0.40  # y_sw: the beam face
  air_spring_half_span: 0.70      # d_s
  air_spring_height: 0.90         # z_as
suspension:                   # per element
  running_tyre: {vertical_stiffness: 1.2e+6, vertical_damping: 3.0e+3,
                 cornering_coefficient: 9.4}       # 1/rad: C_alpha = 9.4 x static load
  guide_wheel: {radial_stiffness: 0.8e+6, radial_damping: 2.0e+3, preload: 8.0e+3,        # preload N per wheel
                cornering_stiffness: 75.0e+3}     # N/rad
  stabilizing_wheel: {radial_stiffness: 0.8e+6, radial_damping: 2.0e+3, preload: 8.0e+3,
                      cornering_stiffness: 75.0e+3}
  air_spring: {vertical_stiffness: 0.35e+6, lateral_stiffness: 0.28e+6, longitudinal_stiffness: 0.20e+6,
               vertical_damping: 14.0e+3, lateral_damping: 20.0e+3}
  anti_roll_bar: {roll_stiffness: 0.0}   # N m/rad per bogie; none in the reference car
outline:                      # for drawings and ride evaluation points; not used by the dynamics
  body_length: 11.2           # m (sourced: SUTRA end car)
  body_width: 3.08            # m (sourced)
  body_height: 3.2            # m, the box used for the inertia estimate
  floor_height: 1.20          # m above the running surface
  running_tyre_diameter: 0.94 # m (sourced)
  guide_wheel_diameter: 0.55  # m (21.5 in, the thesis' guide tyres)
  beam_width: 0.80            # m (sourced)
  beam_height: 1.40           # m
payload:                      # passengers, a uniform thin slab on the car body
  passenger_mass: 75.0        # kg per passenger
  height: 2.10                # m, height of the payload's CG above the running surface
  length: 10.0                # m
  width: 2.8                  # m
load_cases: {AW0: 0, AW1: 20, AW2: 90, AW3: 159}   # passengers
