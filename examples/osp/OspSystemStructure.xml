<?xml version="1.0" encoding="utf-8" ?>
<!-- seacrane's exp3 (FSMC with Kalman compensation on the simulated rig, irregular roll) as
     two FMUs coupled by OSP's fixed-step master at the control period, 0.01 s. Build the
     FMUs beside this file first (examples/osp/README.md). The master's exchange after
     each step is the rig's one sample of computation delay: the plant's parameter
     master_delay_samples = 1 takes it off the plant's own delay line, so the pair is the
     closed loop of `seacrane run exp3`. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"
                    version="0.1">
    <StartTime>0.0</StartTime>
    <BaseStepSize>0.01</BaseStepSize>
    <Algorithm>fixedStep</Algorithm>
    <Simulators>
        <Simulator name="plant" source="exp3-plant.fmu" stepSize="0.01">
            <InitialValues>
                <InitialValue variable="master_delay_samples">
                    <Integer value="1"/>
                </InitialValue>
            </InitialValues>
        </Simulator>
        <Simulator name="controller" source="exp3-controller.fmu" stepSize="0.01"/>
    </Simulators>
    <Connections>
        <VariableConnection>
            <Variable simulator="plant" name="meas.trolley_y"/>
            <Variable simulator="controller" name="meas.trolley_y"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.rope_angle_rel"/>
            <Variable simulator="controller" name="meas.rope_angle_rel"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.roll"/>
            <Variable simulator="controller" name="meas.roll"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.gantry_x"/>
            <Variable simulator="controller" name="meas.gantry_x"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.rope_angle_lat"/>
            <Variable simulator="controller" name="meas.rope_angle_lat"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.pitch"/>
            <Variable simulator="controller" name="meas.pitch"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.heave"/>
            <Variable simulator="controller" name="meas.heave"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.rope_length"/>
            <Variable simulator="controller" name="meas.rope_length"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.deck_z"/>
            <Variable simulator="controller" name="meas.deck_z"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.base_x"/>
            <Variable simulator="controller" name="meas.base_x"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.base_y"/>
            <Variable simulator="controller" name="meas.base_y"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="plant" name="meas.yaw"/>
            <Variable simulator="controller" name="meas.yaw"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="controller" name="force"/>
            <Variable simulator="plant" name="force"/>
        </VariableConnection>
        <VariableConnection>
            <Variable simulator="controller" name="force_x"/>
            <Variable simulator="plant" name="force_x"/>
        </VariableConnection>
    </Connections>
</OspSystemStructure>
