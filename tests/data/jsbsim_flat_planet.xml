<?xml version="1.0"?>
<!-- A spherical, non-rotating planet so large that it is flat for an aircraft: gravity
     GM/r^2 = 9.80665 m/s^2 at its surface and varies by 2h/R < 1e-6 below 15 km; its
     transport rate V/R < 1e-8 rad/s. Used by the tests to make JSBSim fly the flat-Earth,
     constant-g equations of trimopt's imported models. -->
<planet name="flat-constant-g">
  <semimajor_axis unit="FT"> 1.0e11 </semimajor_axis>
  <semiminor_axis unit="FT"> 1.0e11 </semiminor_axis>
  <rotation_rate unit="RAD/SEC"> 0.0 </rotation_rate>
  <GM unit="FT3/SEC2"> 3.217404855643044e+23 </GM>
  <J2> 0.0 </J2>
</planet>
