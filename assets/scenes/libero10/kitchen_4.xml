<!-- LIBERO-10 kitchen 4 (task 3): the white cabinet with its bottom drawer, a black bowl, a wine bottle and a wine rack -->
<mujoco model="libero10_kitchen_4">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/kitchen.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../fixtures/libero/white_cabinet.xml"/>
  <include file="../../fixtures/libero/wine_rack.xml"/>
  <include file="../../objects/libero/black_bowl.xml"/>
  <include file="../../objects/libero/wine_bottle.xml"/>
</mujoco>
