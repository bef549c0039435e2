<!-- LIBERO-10 kitchen 3 (task 2): the flat stove, a moka pot and a frying pan -->
<mujoco model="libero10_kitchen_3">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/kitchen.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../fixtures/libero/flat_stove.xml"/>
  <include file="../../objects/libero/moka_pot.xml"/>
  <include file="../../objects/libero/frypan.xml"/>
</mujoco>
