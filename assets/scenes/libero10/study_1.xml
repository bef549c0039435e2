<!-- LIBERO-10 study 1 (task 5): the desk caddy, a black book and a mug -->
<mujoco model="libero10_study_1">
  <compiler angle="radian" autolimits="true"/>
  <include file="../../rooms/study.xml"/>
  <include file="../../rooms/object_defaults.xml"/>
  <include file="../../robots/panda.xml"/>
  <include file="../../fixtures/libero/desk_caddy.xml"/>
  <include file="../../objects/libero/black_book.xml"/>
  <include file="../../objects/libero/white_yellow_mug.xml"/>
</mujoco>
