<!-- LIBERO-10 kitchen 8 (task 8): the flat stove and two moka pots -->
<mujoco model="libero10_kitchen_8">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/kitchen.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../fixtures/libero/flat_stove.xml"/>
  <include file="../../objects/libero/moka_pot_1.xml"/>
  <include file="../../objects/libero/moka_pot_2.xml"/>
</mujoco>
