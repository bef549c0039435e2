<!-- LIBERO-10 kitchen 6 (task 9): the microwave, a yellow and white mug and a white porcelain mug -->
<mujoco model="libero10_kitchen_6">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/kitchen.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../fixtures/libero/microwave.xml"/>
  <include file="../../objects/libero/white_yellow_mug.xml"/>
  <include file="../../objects/libero/porcelain_mug.xml"/>
</mujoco>
