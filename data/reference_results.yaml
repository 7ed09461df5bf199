# Published numbers of the reference vehicle, asserted by the book's
# chapters, and the inputs they come from (checked first in every chapter).
# Rewritten only on purpose: python scripts/refresh_notebooks.py --published
inputs:
  vehicle:
    sha256: 0af98353a1e3a8d6deed936e4de09ce5befdf66205f2b1a5c9c1492db50e1395
    values: {name: Reference straddle monorail car (two-axle bogies), gravity: 9.81, car_body.mass: 10500.0,
      car_body.roll_inertia: 17260.0, car_body.pitch_inertia: 118720.0, car_body.yaw_inertia: 118060.0,
      car_body.cg_height: 1.9, bogie.mass: 2250.0, bogie.roll_inertia: 739.0, bogie.pitch_inertia: 1502.0,
      bogie.yaw_inertia: 1397.0, bogie.cg_height: 0.25, bogie.half_spacing: 3.5, geometry.axle_half_wheelbase: 0.75,
      geometry.running_tyre_half_track: 0.2, geometry.guide_wheel_half_base: 0.75, geometry.guide_wheel_height: -0.35,
      geometry.guide_wheel_contact_half_width: 0.4, geometry.stabilizing_wheel_height: -1.0, geometry.stabilizing_wheel_contact_half_width: 0.4,
      geometry.air_spring_half_span: 0.7, geometry.air_spring_height: 0.9, suspension.running_tyre.vertical_stiffness: 1200000.0,
      suspension.running_tyre.vertical_damping: 3000.0, suspension.running_tyre.cornering_coefficient: 9.4,
      suspension.guide_wheel.radial_stiffness: 800000.0, suspension.guide_wheel.radial_damping: 2000.0,
      suspension.guide_wheel.preload: 8000.0, suspension.guide_wheel.cornering_stiffness: 75000.0, suspension.stabilizing_wheel.radial_stiffness: 800000.0,
      suspension.stabilizing_wheel.radial_damping: 2000.0, suspension.stabilizing_wheel.preload: 8000.0,
      suspension.stabilizing_wheel.cornering_stiffness: 75000.0, suspension.air_spring.vertical_stiffness: 250000.0,
      suspension.air_spring.lateral_stiffness: 200000.0, suspension.air_spring.longitudinal_stiffness: 150000.0,
      suspension.air_spring.vertical_damping: 10000.0, suspension.air_spring.lateral_damping: 15000.0,
      suspension.anti_roll_bar.roll_stiffness: 0.0, outline.body_length: 11.2, outline.body_width: 3.08,
      outline.body_height: 3.2, outline.floor_height: 1.2, outline.running_tyre_diameter: 0.94, outline.guide_wheel_diameter: 0.55,
      outline.beam_width: 0.8, outline.beam_height: 1.4, payload.passenger_mass: 75.0, payload.height: 2.1,
      payload.length: 10.0, payload.width: 2.8, load_cases.AW0: 0, load_cases.AW1: 20, load_cases.AW2: 90,
      load_cases.AW3: 159}
  scenarios:
    sha256: 10963b6821666f824558ede86c72d90c561b4fa08b9490fa4112d788246f7d17
    values: {simulation.duration: 20.0, simulation.time_step: 0.001, simulation.lead_in: 5.0, scenarios.S1.title: 'Good
        track, empty car', scenarios.S1.track: good, scenarios.S1.load_case: AW0, scenarios.S1.speed_kmh: 30,
      scenarios.S1.vertical.amplitude: 0.003, scenarios.S1.vertical.wavelength: 12.0, scenarios.S1.lateral.amplitude: 0.002,
      scenarios.S1.lateral.wavelength: 18.0, scenarios.S2.title: 'Average track, normal load', scenarios.S2.track: average,
      scenarios.S2.load_case: AW2, scenarios.S2.speed_kmh: 50, scenarios.S2.vertical.amplitude: 0.005,
      scenarios.S2.vertical.wavelength: 10.0, scenarios.S2.lateral.amplitude: 0.003, scenarios.S2.lateral.wavelength: 15.0,
      scenarios.S3.title: 'Poor track, crush load', scenarios.S3.track: poor, scenarios.S3.load_case: AW3,
      scenarios.S3.speed_kmh: 80, scenarios.S3.vertical.amplitude: 0.008, scenarios.S3.vertical.wavelength: 8.0,
      scenarios.S3.lateral.amplitude: 0.005, scenarios.S3.lateral.wavelength: 12.0}
modal:
  AW0:
    frequencies_hz: [0.4496626635, 1.009409373, 1.475197788, 1.500862762, 1.57428806, 4.385912597, 4.411213345,
      5.941620432, 5.942062058, 6.904446452, 6.904875713, 7.739710581, 7.741079113, 13.65267653, 13.65282958]
    damping_ratios: [0.03205360032, 0.1128890469, 0.1684201685, 0.2015951217, 0.1708009201, 0.6730351226,
      0.7050499206, 0.04314210578, 0.04314118781, 0.0517958674, 0.05178715894, 0.1540047726, 0.1546646385,
      0.1769060042, 0.1769847794]
    dt_crit: 0.02331457259
  AW1:
    frequencies_hz: [0.4222216253, 0.9593348479, 1.380272548, 1.45754469, 1.499314027, 4.372045823, 4.395555773,
      5.941620432, 5.942012705, 6.904446452, 6.9048531, 7.737740299, 7.739428523, 13.65262806, 13.65275464]
    damping_ratios: [0.03012462791, 0.1088240734, 0.1576426329, 0.1985599536, 0.16231921, 0.6642785088,
      0.6945001577, 0.04314210578, 0.04314065782, 0.0517958674, 0.05178752942, 0.1530530869, 0.1538701503,
      0.1770112709, 0.1770743692]
    dt_crit: 0.02331470056
  AW2:
    frequencies_hz: [0.3549840976, 0.8290482834, 1.151842913, 1.30227766, 1.334160148, 4.340392991, 4.360405265,
      5.941620432, 5.941902411, 6.904446452, 6.904781343, 7.733602014, 7.735568672, 13.65251646, 13.65259505]
    damping_ratios: [0.02540175864, 0.09708745965, 0.1316649967, 0.1403400192, 0.1876443925, 0.6442056905,
      0.6700060695, 0.04314210578, 0.04313991987, 0.0517958674, 0.05178883224, 0.1510393979, 0.1519994178,
      0.1772479158, 0.1772706439]
    dt_crit: 0.0233149731
  AW3:
    frequencies_hz: [0.3126399243, 0.741590668, 1.01051411, 1.168482999, 1.240617332, 4.322434737, 4.340328717,
      5.941620432, 5.941841219, 6.904446452, 6.90472807, 7.731451132, 7.73331681, 13.6524525, 13.65251017]
    damping_ratios: [0.02241907426, 0.08839349722, 0.1155639147, 0.1256147835, 0.177723135, 0.6327785539,
      0.6554869798, 0.04314210578, 0.04313982968, 0.0517958674, 0.0517898695, 0.1499854476, 0.1509002822,
      0.1773797168, 0.177380577]
    dt_crit: 0.02331511804
static:
  AW0: {tyre_load_kN: 18.39375, car_z_mm: -118.333125}
  AW1: {tyre_load_kN: 20.233125, car_z_mm: -134.5809375}
  AW2: {tyre_load_kN: 26.6709375, car_z_mm: -191.4482812}
  AW3: {tyre_load_kN: 33.01678125, car_z_mm: -247.5032344}
  AW2_lateral_10kN_forces_kN: [31.42287688, 31.42287688, -4.265289554, -4.265289554, 6.030579109, 21.91899812,
    21.91899812, 4.265289554, 4.265289554, -6.030579109, 31.42287688, 31.42287688, -4.265289554, -4.265289554,
    6.030579109, 21.91899812, 21.91899812, 4.265289554, 4.265289554, -6.030579109]
scenarios:
  S1:
    peak_displacement: [0.004928316909, 0.001899321826, 0.002902069142, 0.0009286146559, 0.0006701245326,
      0.002049140899, 0.002870947279, 0.001090927169, 0.001509818076, 0.0006612656083, 0.002880567131,
      0.002878812645, 0.001290879584, 0.001502071565, 0.0006672765122]
    rms_acceleration: [0.02184890955, 0.01370093636, 0.01266859364, 0.0125109053, 0.00378442968, 0.008423937324,
      0.03860047553, 0.004655578827, 0.02069956484, 0.004157922023, 0.01605732101, 0.04000336994, 0.00714616076,
      0.0384896595, 0.00675020621]
    max_tyre_ratio: 0.02515641223
  S2:
    peak_displacement: [0.000871062026, 0.005659556415, 0.0007720109818, 0.003520251425, 0.003030445808,
      0.004086192692, 0.004652051267, 0.00444088405, 0.003296718526, 0.001509431224, 0.003564655916, 0.004735561488,
      0.004474754292, 0.003347741745, 0.00154630937]
    rms_acceleration: [0.00345878741, 0.2808829486, 0.006374611465, 0.1832485857, 0.06479899716, 0.08309463051,
      0.2297942049, 0.09527390942, 0.1777500541, 0.03622012052, 0.06978629763, 0.2557679415, 0.09586083858,
      0.1983659908, 0.07114048157]
    max_tyre_ratio: 0.1272547113
  S3:
    peak_displacement: [0.0008751700947, 0.002120670112, 0.0009546105532, 0.0009515996438, 0.000674636259,
      0.003744970286, 0.006977446748, 0.002756819769, 0.009293425592, 0.003386344398, 0.003132240479,
      0.00708381588, 0.002825292766, 0.009181576588, 0.003419652474]
    rms_acceleration: [0.03078318193, 0.2815000809, 0.04738683463, 0.05381268969, 0.03101544627, 0.3062645471,
      1.457604429, 0.2119578239, 1.490345765, 0.2869472958, 0.2694104058, 1.473564981, 0.2380492805, 1.596565418,
      0.3491715785]
    max_tyre_ratio: 0.1737631651
