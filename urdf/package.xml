<?xml version="1.0"?>
<!-- Lets Drake's parser resolve package://biped_drake/... to this folder. -->
<package format="2">
  <name>biped_drake</name>
  <version>0.1.0</version>
  <description>URDF of the 12-DOF semi-active biped (Table I of the paper).</description>
  <maintainer email="biped-drake@example.invalid">biped_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
