<!-- LIBERO-10 living room 2 (tasks 0 and 1): basket, both cans and five groceries -->
<mujoco model="libero10_living_room_2">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/living_room.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../objects/libero/basket.xml"/>
  <include file="../../objects/libero/alphabet_soup.xml"/>
  <include file="../../objects/libero/tomato_sauce.xml"/>
  <include file="../../objects/libero/cream_cheese.xml"/>
  <include file="../../objects/libero/ketchup.xml"/>
  <include file="../../objects/libero/milk.xml"/>
  <include file="../../objects/libero/orange_juice.xml"/>
  <include file="../../objects/libero/butter.xml"/>
</mujoco>
